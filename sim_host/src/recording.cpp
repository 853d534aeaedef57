// SPDX-License-Identifier: MIT
#include "sim/recording.hpp"

#include <algorithm>
#include <cmath>

#include "hal/host/audio_input.hpp"

namespace sim {

bool readAudioFile(const std::string& path, double offsetS, double durationS, std::vector<std::int16_t>& samples,
                   int& sampleRateHz, std::string& error) {
    hal::host::AudioInput input;
    if (!input.openFile(path)) {
        error = input.error();
        return false;
    }
    sampleRateHz = input.info().sampleRateHz;
    if (sampleRateHz < 8000 || sampleRateHz > 48000) {
        error = path + ": sample rate " + std::to_string(sampleRateHz) + " Hz is outside 8000..48000 (resample it)";
        return false;
    }
    const std::int64_t skip = static_cast<std::int64_t>(std::llround(offsetS * sampleRateHz));
    const std::int64_t keep = static_cast<std::int64_t>(std::ceil(durationS * sampleRateHz));
    std::vector<float> block(4096);
    std::int64_t position = 0;
    samples.clear();
    while (static_cast<std::int64_t>(samples.size()) < keep) {
        const int n = input.read(block.data(), static_cast<int>(block.size()));
        if (n <= 0) {
            break;
        }
        for (int i = 0; i < n; ++i, ++position) {
            if (position < skip || static_cast<std::int64_t>(samples.size()) >= keep) {
                continue;
            }
            // Quantised to 16 bits, as the MCU's microphone port delivers; NaN becomes 0.
            const float x =
                std::isfinite(block[static_cast<std::size_t>(i)]) ? block[static_cast<std::size_t>(i)] : 0.0f;
            const long q = std::lround(static_cast<double>(x) * 32768.0);
            samples.push_back(static_cast<std::int16_t>(std::clamp(q, -32768L, 32767L)));
        }
    }
    if (!input.ok()) {
        error = input.error();
        return false;
    }
    if (position <= skip) {
        error = path + ": audio offset " + std::to_string(offsetS) + " s is past the end of the recording";
        return false;
    }
    return true;
}

}  // namespace sim
