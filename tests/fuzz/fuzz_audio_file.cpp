// SPDX-License-Identifier: MIT
// libFuzzer target: the audio-file path (hal::host::AudioInput::openFile + read + decimation)
// on arbitrary bytes written to a temporary file (the reader takes a path, like the CLI).
// Property: no crash, no sanitizer report, no exception; a rejected file gives a one-line error
// that names the file; an accepted integer-PCM file yields samples in [-1, 1] (float files may pass NaN/Inf
// or out-of-range values through unchanged, by design: the detector's fail-safe handles them;
// lossy codecs may overshoot full scale slightly).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "fuzz_input.hpp"
#include "hal/host/audio_input.hpp"

namespace {

/// One temporary file per fuzzing process, removed at exit.
struct TempFile {
    std::string path = "/tmp/earshot_fuzz_audio_" + std::to_string(::getpid()) + ".bin";
    ~TempFile() { std::remove(path.c_str()); }
};

const std::string& tempPath() {
    static const TempFile file;
    return file.path;
}

/// Integer PCM decodes to [-1, 1] exactly; lossy codecs may overshoot and float files pass through.
bool isIntegerPcm(const std::string& format) { return format.find("PCM") != std::string::npos; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) {
        return 0;
    }
    // The first byte picks the decimation target; the rest is the file.
    const int decimateTo = (data[0] & 3u) == 0 ? 0 : 8000 * (data[0] & 3u);
    const std::string& path = tempPath();
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr) {
        return 0;
    }
    if (size > 1) {
        (void)std::fwrite(data + 1, 1, size - 1, f);
    }
    std::fclose(f);

    hal::host::AudioInput input;
    if (!input.openFile(path)) {
        const std::string& error = input.error();
        fuzz::require(!error.empty());
        fuzz::require(error.rfind(path, 0) == 0);              // names the file first
        fuzz::require(error.find('\n') == std::string::npos);  // one line
        return 0;
    }
    fuzz::require(input.info().sampleRateHz > 0 && input.info().channels >= 1);
    if (decimateTo > 0) {
        const int rate = input.decimateToAtMost(decimateTo);
        fuzz::require(rate > 0);
    }
    const bool integerPcm = isIntegerPcm(input.info().format);
    std::vector<float> buffer(1024);
    long total = 0;
    for (int block = 0; block < 1024; ++block) {  // bounded: compressed formats can expand
        const int got = input.read(buffer.data(), static_cast<int>(buffer.size()));
        fuzz::require(got >= 0 && got <= static_cast<int>(buffer.size()));
        if (got == 0) {
            break;
        }
        total += got;
        if (integerPcm && input.info().sampleRateHz == input.sourceRateHz()) {
            for (int i = 0; i < got; ++i) {
                fuzz::require(std::isfinite(buffer[static_cast<std::size_t>(i)]) &&
                              std::fabs(buffer[static_cast<std::size_t>(i)]) <= 1.0f);
            }
        }
    }
    if (!input.ok()) {
        fuzz::require(input.error().rfind(path, 0) == 0 && input.error().find('\n') == std::string::npos);
    }
    (void)total;
    return 0;
}
