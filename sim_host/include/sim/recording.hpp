// SPDX-License-Identifier: MIT
#pragma once
// Reads a recording for the simulator: mono 16-bit samples from offsetS, at most durationS long.
#include <cstdint>
#include <string>
#include <vector>

namespace sim {

/// False with a one-line error naming the file.
[[nodiscard]] bool readAudioFile(const std::string& path, double offsetS, double durationS,
                                 std::vector<std::int16_t>& samples, int& sampleRateHz, std::string& error);

}  // namespace sim
