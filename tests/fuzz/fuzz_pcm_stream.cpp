// SPDX-License-Identifier: MIT
// libFuzzer target: the raw PCM stream path (AudioInput::openRaw over a FILE*, as `--raw` reads
// stdin) and TimedAudioSource's int16 delivery. The first 4 bytes pick the sample format,
// channel count (0..65: 0 and 65 are invalid), rate (0 is invalid) and decimation; the rest is
// the stream. Property: no crash, no sanitizer report; bad parameters give a one-line error that
// names the stream; integer formats decode to [-1, 1]; the int16 source delivers at most what
// was asked and never more samples than the stream holds.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "fuzz_input.hpp"
#include "hal/host/audio_input.hpp"
#include "hal/host/timed_audio_source.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 4) {
        return 0;
    }
    using hal::host::RawSampleFormat;
    const auto format = static_cast<RawSampleFormat>(data[0] % 6);
    const int channels = data[1] % 66;
    static constexpr int kRates[] = {0, 8000, 16000, 22050, 44100, 48000, 96000, 192000};
    const int rate = kRates[data[2] % 8];
    const bool decimate = (data[3] & 1u) != 0;
    const bool timed = (data[3] & 2u) != 0;
    const std::string name = "<stdin>";

    // fmemopen of zero bytes is an error on glibc; give it one dummy byte and skip it.
    std::vector<std::uint8_t> stream(data + 4, data + size);
    stream.push_back(0);
    std::FILE* f = ::fmemopen(stream.data(), stream.size() - 1 == 0 ? 1 : stream.size() - 1, "rb");
    if (f == nullptr) {
        return 0;
    }
    if (stream.size() == 1) {
        (void)std::fgetc(f);
    }
    hal::host::AudioInput input;
    if (!input.openRaw(f, name, format, rate, channels)) {
        fuzz::require(rate <= 0 || channels < 1 || channels > 64);
        fuzz::require(input.error().rfind(name, 0) == 0 && input.error().find('\n') == std::string::npos);
        std::fclose(f);
        return 0;
    }
    fuzz::require(rate > 0 && channels >= 1 && channels <= 64);
    if (decimate) {
        fuzz::require(input.decimateToAtMost(16000) > 0);
    }
    const std::size_t maxFrames =
        (size - 4) / static_cast<std::size_t>(hal::host::rawSampleBytes(format)) / static_cast<std::size_t>(channels);
    const bool integer = format != RawSampleFormat::F32LE && format != RawSampleFormat::F64LE;
    if (timed) {
        hal::host::TimedAudioSource source(input);
        std::vector<std::int16_t> buffer(300);
        std::size_t delivered = 0;
        for (int tick = 1; tick <= 400; ++tick) {
            source.advanceToTick(tick, 100);
            hal::AudioRead got{};
            for (int chunk = 0; chunk < 64; ++chunk) {
                const hal::Status status = source.read(buffer.data(), static_cast<int>(buffer.size()), got);
                fuzz::require(got.samples >= 0 && got.samples <= static_cast<int>(buffer.size()));
                if (status != hal::Status::Ok || got.samples == 0) {
                    break;
                }
                delivered += static_cast<std::size_t>(got.samples);
            }
            if (source.finished()) {
                break;
            }
        }
        fuzz::require(decimate || delivered <= maxFrames);
    } else {
        std::vector<float> buffer(777);  // odd size: partial frames straddle reads
        std::size_t total = 0;
        for (int block = 0; block < 4096; ++block) {
            const int got = input.read(buffer.data(), static_cast<int>(buffer.size()));
            fuzz::require(got >= 0 && got <= static_cast<int>(buffer.size()));
            if (got == 0) {
                break;
            }
            total += static_cast<std::size_t>(got);
            if (integer && !decimate) {
                for (int i = 0; i < got; ++i) {
                    const float x = buffer[static_cast<std::size_t>(i)];
                    fuzz::require(std::isfinite(x) && std::fabs(x) <= 1.0f);
                }
            }
        }
        fuzz::require(decimate || total <= maxFrames);
    }
    std::fclose(f);
    return 0;
}
