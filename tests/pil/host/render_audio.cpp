// SPDX-License-Identifier: MIT
// Host tool for the firmware trial: renders a scenario's audio timeline with the simulator's own
// sim::renderJackhammer and writes raw int16 little-endian PCM (atomically: temp + rename).
// usage: pil-render-audio --rate HZ --duration S --snr-db DB --blow-rate-hz HZ --seed N
//                         --on START:END[,START:END...] --out FILE
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "hal_host/atomic_file.hpp"
#include "sim/jackhammer_synth.hpp"

namespace {

[[noreturn]] void die(const std::string& what) {
    std::fprintf(stderr, "pil-render-audio: %s\n", what.c_str());
    std::exit(1);
}

double toNumber(const std::string& flag, const std::string& text) {
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || end == nullptr || *end != '\0' || errno != 0) {
        die(flag + ": '" + text + "' is not a number");
    }
    return value;
}

std::vector<std::pair<double, double>> toIntervals(const std::string& text) {
    std::vector<std::pair<double, double>> out;
    std::size_t pos = 0;
    while (pos < text.size()) {
        std::size_t comma = text.find(',', pos);
        if (comma == std::string::npos) {
            comma = text.size();
        }
        const std::string item = text.substr(pos, comma - pos);
        const std::size_t colon = item.find(':');
        if (colon == std::string::npos) {
            die("--on: '" + item + "' is not START:END");
        }
        out.emplace_back(toNumber("--on", item.substr(0, colon)), toNumber("--on", item.substr(colon + 1)));
        pos = comma + 1;
    }
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    sim::SynthSpec spec;
    std::string outPath;
    for (int i = 1; i < argc; ++i) {
        const std::string flag = argv[i];
        if (i + 1 >= argc) {
            die(flag + ": missing value");
        }
        const std::string value = argv[++i];
        if (flag == "--rate") {
            spec.sampleRateHz = static_cast<int>(toNumber(flag, value));
        } else if (flag == "--duration") {
            spec.durationS = toNumber(flag, value);
        } else if (flag == "--snr-db") {
            spec.snrDb = toNumber(flag, value);
        } else if (flag == "--blow-rate-hz") {
            spec.blowRateHz = toNumber(flag, value);
        } else if (flag == "--seed") {
            spec.seed = static_cast<std::uint64_t>(std::strtoull(value.c_str(), nullptr, 10));
        } else if (flag == "--on") {
            spec.onIntervalsS = toIntervals(value);
        } else if (flag == "--out") {
            outPath = value;
        } else {
            die("unknown flag '" + flag + "'");
        }
    }
    if (outPath.empty() || spec.durationS <= 0.0 || spec.sampleRateHz <= 0) {
        die("need --out, a positive --duration and --rate");
    }
    const std::vector<std::int16_t> pcm = sim::renderJackhammer(spec);
    hal::host::AtomicFile file(outPath);
    if (!file.ok()) {
        die(file.error());
    }
    bool ok = true;
    for (const std::int16_t s : pcm) {  // little-endian whatever the host
        const unsigned char bytes[2] = {static_cast<unsigned char>(static_cast<std::uint16_t>(s) & 0xffu),
                                        static_cast<unsigned char>(static_cast<std::uint16_t>(s) >> 8)};
        ok = ok && std::fwrite(bytes, 1, 2, file.stream()) == 2;
    }
    if (!ok) {
        file.discard();  // die() exits without running destructors
        die(outPath + ": write failed");
    }
    if (!file.commit()) {
        die(file.error());
    }
    return 0;
}
