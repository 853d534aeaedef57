// SPDX-License-Identifier: MIT
// Image sources rendered sample by sample with exact fractional delays; the diffuse parts from
// diffuse_field.cpp; the noise levelled to the SNR and the mix to its output level.
#include "sim/multichannel_render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/fractional_delay.hpp"
#include "sim/gaussian.hpp"
#include "sim/rng.hpp"

namespace sim {

namespace {

Channels zeros(std::size_t mics, std::size_t samples) { return Channels(mics, std::vector<double>(samples, 0.0)); }

void addTo(Channels& acc, const Channels& x, double gain) {
    for (std::size_t m = 0; m < acc.size(); ++m) {
        for (std::size_t i = 0; i < acc[m].size(); ++i) {
            acc[m][i] += gain * x[m][i];
        }
    }
}

void scale(Channels& x, double gain) {
    for (auto& channel : x) {
        for (double& v : channel) {
            v *= gain;
        }
    }
}

/// Scales x to mean square `target` (left as it is if silent).
void levelTo(Channels& x, double target) {
    const double p = power(x);
    if (p > 0.0) {
        scale(x, std::sqrt(target / p));
    }
}

double distance3(const ImageSource& image, Vec2 mic, double micHeightM) {
    const double dx = image.xM - mic.x;
    const double dy = image.yM - mic.y;
    const double dz = image.zM - micHeightM;
    return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace

std::vector<ImageSource> imageSources(const PointSource& source, const SiteAcoustics& acoustics) {
    const Vec2 p = source.positionM;
    const double h = source.heightM;
    const double ground = acoustics.groundReflection;
    std::vector<ImageSource> images{{p.x, p.y, h, 1.0}};
    if (ground > 0.0) {
        images.push_back({p.x, p.y, -h, ground});
    }
    for (const ReflectingWall& w : acoustics.walls) {
        const double side = w.offsetM - (w.normal.x * p.x + w.normal.y * p.y);
        if (!(side > 0.0)) {
            continue;
        }
        const Vec2 q{p.x + 2.0 * side * w.normal.x, p.y + 2.0 * side * w.normal.y};
        images.push_back({q.x, q.y, h, w.reflection});
        if (ground > 0.0) {
            images.push_back({q.x, q.y, -h, w.reflection * ground});
        }
    }
    return images;
}

Channels renderPaths(const PointSource& source, const std::vector<Vec2>& mics, const RobotMotion& robot,
                     const SiteAcoustics& acoustics, int rateHz, std::size_t samples) {
    const FractionalDelay& delay = FractionalDelay::instance();
    Channels out = zeros(mics.size(), samples);
    const std::vector<ImageSource> images = imageSources(source, acoustics);
    const double rate = static_cast<double>(rateHz);
    const double samplesPerM = rate / acoustics.speedOfSoundMps;
    const double lead = static_cast<double>(source.leadSamples);
    const double* s = source.signal.data();
    const std::size_t size = source.signal.size();
    // Kernel weights and gain per microphone and path. At rest a path's delay is one number:
    // its position then advances by exactly one sample per sample, its weights stay.
    const std::size_t paths = images.size();
    std::vector<FractionalDelay::Taps> taps(mics.size() * paths);
    std::vector<double> gain(mics.size() * paths);
    const bool still = robot.speedMps == 0.0 && robot.yawRateRadps == 0.0;
    for (std::size_t n = 0; n < samples; ++n) {
        if (still && n > 0) {
            for (FractionalDelay::Taps& t : taps) {
                ++t.first;
            }
        } else {
            const Pose pose = poseAt(robot, static_cast<double>(n) / rate);
            for (std::size_t m = 0; m < mics.size(); ++m) {
                const Vec2 mic = toWorld(pose, mics[m]);
                for (std::size_t i = 0; i < paths; ++i) {
                    const double r = distance3(images[i], mic, acoustics.micHeightM);
                    delay.place(static_cast<double>(n) + lead - r * samplesPerM, taps[m * paths + i]);
                    gain[m * paths + i] = images[i].gain / r;
                }
            }
        }
        for (std::size_t m = 0; m < mics.size(); ++m) {
            double sum = 0.0;
            for (std::size_t i = 0; i < paths; ++i) {
                sum += gain[m * paths + i] * FractionalDelay::apply(s, size, taps[m * paths + i]);
            }
            out[m][n] = sum;
        }
    }
    return out;
}

double longestPathM(const PointSource& source, const SiteAcoustics& acoustics, const Pose& start, double radiusM) {
    double longest = 0.0;
    for (const ImageSource& image : imageSources(source, acoustics)) {
        const double horizontal = std::hypot(image.xM - start.xM, image.yM - start.yM) + radiusM;
        longest = std::max(longest, std::hypot(horizontal, image.zM - acoustics.micHeightM));
    }
    return longest;
}

double power(const Channels& channels) {
    double sum = 0.0;
    std::size_t count = 0;
    for (const auto& channel : channels) {
        for (const double v : channel) {
            sum += v * v;
        }
        count += channel.size();
    }
    return count > 0 ? sum / static_cast<double>(count) : 0.0;
}

SiteRender renderSite(const SiteScene& scene) {
    const std::size_t micCount = scene.mics.size();
    const std::size_t n = scene.samples;
    const int rate = scene.sampleRateHz;
    const SiteAcoustics& acoustics = scene.acoustics;
    Rng seeds(scene.seed);
    const std::uint64_t tailSeed = seeds.next();
    const std::uint64_t diffuseSeed = seeds.next();
    const std::uint64_t sensorSeed = seeds.next();

    // Directional parts, then the tails of all sources at once (one set of impulse responses).
    SiteRender out;
    out.target = renderPaths(scene.target, scene.mics, scene.robot, acoustics, rate, n);
    std::vector<const PointSource*> sources{&scene.target};
    std::vector<double> delaysS;
    const Vec2 centre{scene.robot.start.xM, scene.robot.start.yM};
    for (const PointSource& s : scene.noise.interferers) {
        sources.push_back(&s);
    }
    for (const PointSource* s : sources) {
        const ImageSource direct{s->positionM.x, s->positionM.y, s->heightM, 1.0};
        delaysS.push_back(distance3(direct, centre, acoustics.micHeightM) / acoustics.speedOfSoundMps);
    }
    const std::vector<Channels> tails = renderTails(sources, delaysS, scene.mics, acoustics, rate, n, tailSeed);
    const double tailPower = power(tails[0]);
    out.directToReverberantDb =
        tailPower > 0.0 ? 10.0 * std::log10(power(out.target) / tailPower) : std::numeric_limits<double>::infinity();
    addTo(out.target, tails[0], 1.0);

    Channels interferers = zeros(micCount, n);
    for (std::size_t i = 0; i < scene.noise.interferers.size(); ++i) {
        addTo(interferers, renderPaths(scene.noise.interferers[i], scene.mics, scene.robot, acoustics, rate, n), 1.0);
        addTo(interferers, tails[i + 1], 1.0);
    }
    Channels diffuse =
        renderDiffuseNoise(scene.noise.pinkCornerHz, scene.mics, acoustics.speedOfSoundMps, rate, n, diffuseSeed);
    Channels sensor = zeros(micCount, n);
    Gaussian gauss(sensorSeed);
    for (auto& channel : sensor) {
        for (double& v : channel) {
            v = gauss.next();
        }
    }

    // Shares of the noise power, then the noise level that gives the SNR.
    const double noisePower = power(out.target) / std::pow(10.0, scene.snrDb / 10.0);
    const double interfererShare =
        scene.noise.interferers.empty() ? 0.0 : std::clamp(scene.noise.interfererShare, 0.0, 1.0);
    const double sensorShare = std::clamp(scene.noise.sensorShare, 0.0, 1.0 - interfererShare);
    levelTo(interferers, interfererShare * noisePower);
    levelTo(sensor, sensorShare * noisePower);
    levelTo(diffuse, (1.0 - interfererShare - sensorShare) * noisePower);
    out.noise = std::move(diffuse);
    addTo(out.noise, interferers, 1.0);
    addTo(out.noise, sensor, 1.0);
    levelTo(out.noise, noisePower);
    const double noiseNow = power(out.noise);
    out.snrDb =
        noiseNow > 0.0 ? 10.0 * std::log10(power(out.target) / noiseNow) : std::numeric_limits<double>::infinity();

    // The mix at its output level.
    Channels mix = out.target;
    addTo(mix, out.noise, 1.0);
    const double mixPower = power(mix);
    const double gain = mixPower > 0.0 ? scene.outputRms / std::sqrt(mixPower) : 0.0;
    scale(out.target, gain);
    scale(out.noise, gain);
    out.interleaved.resize(micCount * n);
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t m = 0; m < micCount; ++m) {
            out.interleaved[i * micCount + m] = static_cast<float>(gain * mix[m][i]);
        }
    }
    return out;
}

}  // namespace sim
