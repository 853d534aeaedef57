// SPDX-License-Identifier: MIT
// The multichannel site renderer against independent oracles computed here in double: impulse
// arrivals and amplitudes from the geometry (|image - mic| / c, gain / r) read off the rendered
// samples' spectrum; a tone heard by a moving, turning robot at the retarded time of a
// trajectory integrated here; the diffuse field's coherence against sinc(k d) and the tail's
// level; the SNR, output level and determinism of a whole site.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "lcg.hpp"
#include "sim/diffuse_field.hpp"
#include "sim/multichannel_render.hpp"
#include "sim/site_scene.hpp"

namespace {

using support::Lcg;
constexpr double kPi = 3.141592653589793;
constexpr int kRate = 16000;
constexpr double kSpeed = 343.0;

struct Point3 {
    double x;
    double y;
    double z;
};

/// A microphone's world position for a robot at (x, y, theta), written out here.
Point3 micInWorld(double x, double y, double theta, sim::Vec2 mic, double height) {
    return {x + std::cos(theta) * mic.x - std::sin(theta) * mic.y,
            y + std::sin(theta) * mic.x + std::cos(theta) * mic.y, height};
}

double distance(Point3 a, Point3 b) {
    return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z));
}

/// sum_n y[n] e^{-i w n}, w = 2 pi f / rate, over the samples [from, to).
std::complex<double> dft(const std::vector<double>& y, double fHz, std::size_t from, std::size_t to) {
    std::complex<double> sum{};
    const double w = 2.0 * kPi * fHz / kRate;
    for (std::size_t n = from; n < to && n < y.size(); ++n) {
        sum += y[n] * std::polar(1.0, -w * static_cast<double>(n));
    }
    return sum;
}

/// A unit impulse leaving the source at t = 0 (after a lead long enough for 120 m).
sim::PointSource impulseAt(sim::Vec2 p, double height, std::size_t length) {
    sim::PointSource s;
    s.positionM = p;
    s.heightM = height;
    s.leadSamples = static_cast<std::size_t>(120.0 / kSpeed * kRate) + 64;
    s.signal.assign(length, 0.0);
    s.signal[s.leadSamples] = 1.0;
    return s;
}

sim::RobotMotion randomPose(Lcg& rng) {
    sim::RobotMotion robot;
    robot.start = {100.0 * rng.uniform() - 50.0, 100.0 * rng.uniform() - 50.0, 2.0 * kPi * rng.uniform()};
    return robot;
}

sim::Vec2 around(const sim::RobotMotion& robot, double d, double a) {
    return {robot.start.xM + d * std::cos(a), robot.start.yM + d * std::sin(a)};
}

}  // namespace

TEST_CASE("renderer: an impulse reaches each microphone at |source - mic| / c with amplitude 1 / r") {
    Lcg rng{5};
    double worstDelay = 0.0;
    double worstGain = 0.0;
    for (int trial = 0; trial < 6; ++trial) {
        sim::SiteAcoustics ac;  // free field: no ground, no walls, no tail
        ac.micHeightM = 0.3 + 0.5 * rng.uniform();
        const sim::RobotMotion robot = randomPose(rng);
        std::vector<sim::Vec2> mics;
        for (int m = 0; m < 3; ++m) mics.push_back({0.3 * rng.uniform() - 0.15, 0.3 * rng.uniform() - 0.15});
        const sim::Vec2 p = around(robot, 3.0 + 27.0 * rng.uniform(), 2.0 * kPi * rng.uniform());
        const double height = 0.2 + rng.uniform();
        const sim::Channels y = sim::renderPaths(impulseAt(p, height, 8192), mics, robot, ac, kRate, 4096);
        REQUIRE(y.size() == mics.size());
        for (std::size_t m = 0; m < mics.size(); ++m) {
            const Point3 mic = micInWorld(robot.start.xM, robot.start.yM, robot.start.thetaRad, mics[m], ac.micHeightM);
            const double r = distance({p.x, p.y, height}, mic);
            const double expectedDelay = r / kSpeed * kRate;  // samples after t = 0
            // The whole-sample peak, then the sub-sample delay from the phase slope over
            // 250-6000 Hz, and the amplitude from the spectrum's magnitude there.
            const auto peak = static_cast<std::size_t>(
                std::max_element(y[m].begin(), y[m].end(),
                                 [](double u, double v) { return std::fabs(u) < std::fabs(v); }) -
                y[m].begin());
            CHECK(std::fabs(static_cast<double>(peak) - expectedDelay) <= 1.0);
            double num = 0.0;
            double den = 0.0;
            double magnitude = 0.0;
            int bins = 0;
            for (double f = 250.0; f <= 6000.0; f += 250.0) {
                const double w = 2.0 * kPi * f / kRate;
                const std::complex<double> z =
                    dft(y[m], f, peak - 40, peak + 40) * std::polar(1.0, w * static_cast<double>(peak));
                num += -std::arg(z) * w;
                den += w * w;
                magnitude += std::abs(z);
                ++bins;
            }
            const double measuredDelay = static_cast<double>(peak) + num / den;
            const double gain = magnitude / bins;
            worstDelay = std::max(worstDelay, std::fabs(measuredDelay - expectedDelay));
            worstGain = std::max(worstGain, std::fabs(gain * r - 1.0));
            CAPTURE(trial);
            CAPTURE(m);
            CHECK(std::fabs(measuredDelay - expectedDelay) < 1e-3);
            CHECK(std::fabs(gain * r - 1.0) < 1e-3);
        }
    }
    MESSAGE("impulse arrivals: worst delay error " << worstDelay << " samples, worst relative gain error "
                                                   << worstGain);
}

TEST_CASE("renderer: ground and wall reflections are the image sources' arrivals, scaled by the coefficients") {
    // Oracle: the spectrum of an impulse's rendering equals sum over images of
    // gain / r e^{-i w r / c}, the images built here (mirror in z = 0 and in the wall's plane).
    Lcg rng{9};
    for (int trial = 0; trial < 4; ++trial) {
        const sim::RobotMotion robot = randomPose(rng);
        const sim::Vec2 p = around(robot, 4.0 + 20.0 * rng.uniform(), 2.0 * kPi * rng.uniform());
        const double height = 0.3 + 0.8 * rng.uniform();
        sim::SiteAcoustics ac;
        ac.micHeightM = 0.5;
        ac.groundReflection = 0.8;
        const double wallAngle = 2.0 * kPi * rng.uniform();
        const sim::Vec2 n{std::cos(wallAngle), std::sin(wallAngle)};
        const double offset = std::max(n.x * p.x + n.y * p.y, n.x * robot.start.xM + n.y * robot.start.yM) + 5.0;
        ac.walls.push_back({n, offset, 0.6});
        // A second wall with the source behind it reflects nothing.
        ac.walls.push_back({n, n.x * p.x + n.y * p.y - 1.0, 0.9});
        const std::vector<sim::Vec2> mics{{0.05, 0.05}, {-0.05, -0.05}};
        const std::size_t samples = 8192;
        const sim::Channels y = sim::renderPaths(impulseAt(p, height, 16384), mics, robot, ac, kRate, samples);

        const double side = offset - (n.x * p.x + n.y * p.y);
        const Point3 mirrored{p.x + 2.0 * side * n.x, p.y + 2.0 * side * n.y, height};
        struct Image {
            Point3 at;
            double gain;
        };
        const Image images[] = {{{p.x, p.y, height}, 1.0},
                                {{p.x, p.y, -height}, 0.8},
                                {mirrored, 0.6},
                                {{mirrored.x, mirrored.y, -height}, 0.6 * 0.8}};
        for (std::size_t m = 0; m < mics.size(); ++m) {
            const Point3 mic = micInWorld(robot.start.xM, robot.start.yM, robot.start.thetaRad, mics[m], ac.micHeightM);
            double scale = 0.0;
            for (const Image& im : images) scale += im.gain / distance(im.at, mic);
            for (double f = 300.0; f <= 6000.0; f += 900.0) {
                const double w = 2.0 * kPi * f / kRate;
                std::complex<double> expected{};
                for (const Image& im : images) {
                    const double r = distance(im.at, mic);
                    expected += im.gain / r * std::polar(1.0, -w * r / kSpeed * kRate);
                }
                const std::complex<double> got = dft(y[m], f, 0, samples);
                CAPTURE(trial);
                CAPTURE(f);
                CHECK(std::abs(got - expected) < 1e-3 * scale);
            }
        }
    }
}

TEST_CASE("renderer: a moving, turning robot hears a tone at the retarded time of its trajectory") {
    // Oracle: the unicycle integrated here (midpoint rule, 0.1 ms steps), and the field of a
    // source at rest, sin(2 pi f (t - r(t) / c)) / r(t), at each microphone's position at t.
    const double f0 = 900.0;
    sim::SiteAcoustics ac;
    ac.micHeightM = 0.5;
    sim::RobotMotion robot;
    robot.start = {3.0, -2.0, 0.4};
    robot.speedMps = 1.5;
    robot.yawRateRadps = 0.8;
    const std::vector<sim::Vec2> mics{{0.05, 0.05}, {-0.05, 0.05}, {-0.05, -0.05}, {0.05, -0.05}};
    sim::PointSource src;
    src.positionM = {12.0, 6.0};
    src.heightM = 1.0;
    src.leadSamples = 2000;
    const std::size_t samples = 16000;
    src.signal.resize(src.leadSamples + samples + 64);
    for (std::size_t j = 0; j < src.signal.size(); ++j) {
        const double t = (static_cast<double>(j) - static_cast<double>(src.leadSamples)) / kRate;
        src.signal[j] = std::sin(2.0 * kPi * f0 * t);
    }
    const sim::Channels y = sim::renderPaths(src, mics, robot, ac, kRate, samples);
    double x = robot.start.xM;
    double yy = robot.start.yM;
    double theta = robot.start.thetaRad;
    double t = 0.0;
    const double h = 1e-4;
    double worst = 0.0;
    for (std::size_t n = 0; n < samples; n += 797) {
        const double target = static_cast<double>(n) / kRate;
        while (t < target - 1e-12) {
            const double step = std::min(h, target - t);
            const double mid = theta + 0.5 * step * robot.yawRateRadps;
            x += step * robot.speedMps * std::cos(mid);
            yy += step * robot.speedMps * std::sin(mid);
            theta += step * robot.yawRateRadps;
            t += step;
        }
        for (std::size_t m = 0; m < mics.size(); ++m) {
            const double r = distance({src.positionM.x, src.positionM.y, src.heightM},
                                      micInWorld(x, yy, theta, mics[m], ac.micHeightM));
            const double expected = std::sin(2.0 * kPi * f0 * (target - r / kSpeed)) / r;
            worst = std::max(worst, std::fabs(y[m][n] - expected) * r);
            CAPTURE(n);
            CAPTURE(m);
            CHECK(std::fabs(y[m][n] - expected) * r < 3e-4);
        }
    }
    MESSAGE("moving robot, 900 Hz tone: worst error " << worst << " of the amplitude 1 / r");
}

TEST_CASE("diffuse field: the noise's coherence between microphones is sinc(k d), the tail has its level") {
    const std::vector<sim::Vec2> mics{{0.05, 0.05}, {-0.05, 0.05}, {-0.05, -0.05}};  // 10 cm and 14.1 cm pairs
    const std::size_t samples = 1u << 17;
    const sim::Channels noise = sim::renderDiffuseNoise(100.0, mics, kSpeed, kRate, samples, 3);
    // Welch: Hann segments of 256, DFT at a few frequencies (bin centres), averaged spectra.
    const int segment = 256;
    std::vector<double> hann(segment);
    for (int i = 0; i < segment; ++i) hann[i] = 0.5 - 0.5 * std::cos(2.0 * kPi * i / segment);
    for (const double fHz : {312.5, 812.5, 1500.0, 2500.0, 4000.0}) {
        std::complex<double> s01{};
        std::complex<double> s02{};
        double p0 = 0.0;
        double p1 = 0.0;
        double p2 = 0.0;
        const double w = 2.0 * kPi * fHz / kRate;
        for (std::size_t start = 0; start + segment <= samples; start += segment / 2) {
            std::complex<double> x[3]{};
            for (int i = 0; i < segment; ++i) {
                const std::complex<double> e = std::polar(hann[i], -w * i);
                for (int m = 0; m < 3; ++m) x[m] += noise[m][start + i] * e;
            }
            s01 += x[0] * std::conj(x[1]);
            s02 += x[0] * std::conj(x[2]);
            p0 += std::norm(x[0]);
            p1 += std::norm(x[1]);
            p2 += std::norm(x[2]);
        }
        const double k = w * kRate / kSpeed;
        auto sinc = [](double v) { return v == 0.0 ? 1.0 : std::sin(v) / v; };
        const std::complex<double> c01 = s01 / std::sqrt(p0 * p1);
        const std::complex<double> c02 = s02 / std::sqrt(p0 * p2);
        CAPTURE(fHz);
        CHECK(std::fabs(c01.real() - sinc(k * 0.1)) < 0.05);
        CHECK(std::fabs(c02.real() - sinc(k * 0.1 * std::sqrt(2.0))) < 0.05);
        CHECK(std::fabs(c01.imag()) < 0.05);
        CHECK(std::fabs(c02.imag()) < 0.05);
    }

    // The tail of a unit-power white source carries 1 / criticalDistance^2 at every microphone.
    sim::SiteAcoustics ac;
    ac.criticalDistanceM = 10.0;
    ac.rt60S = 0.4;
    sim::PointSource white;
    white.leadSamples = 3000;
    Lcg rng{4};
    white.signal.resize(white.leadSamples + 32000);
    for (double& v : white.signal) v = rng.normal();
    const std::vector<sim::Channels> tails = sim::renderTails({&white}, {0.02}, mics, ac, kRate, 32000, 8);
    REQUIRE(tails.size() == 1);
    for (std::size_t m = 0; m < mics.size(); ++m) {
        const double p = sim::power(sim::Channels{tails[0][m]});
        CAPTURE(m);
        CHECK(p * 100.0 == doctest::Approx(1.0).epsilon(0.1));
    }
}

TEST_CASE("site: the measured SNR is the scene's, the mix has its level, the render is deterministic per seed") {
    sim::SiteScene scene;
    scene.samples = 8000;
    scene.mics = {{0.05, 0.05}, {-0.05, 0.05}, {-0.05, -0.05}, {0.05, -0.05}};
    scene.robot.start = {1.0, 2.0, 0.3};
    scene.acoustics.groundReflection = 0.7;
    scene.acoustics.criticalDistanceM = 12.0;
    scene.acoustics.walls.push_back({{0.0, 1.0}, 30.0, 0.5});
    Lcg rng{2};
    auto source = [&rng](sim::Vec2 p) {
        sim::PointSource s;
        s.positionM = p;
        s.leadSamples = 2000;
        s.signal.resize(2000 + 8000 + 64);
        for (double& v : s.signal) v = rng.normal();
        return s;
    };
    scene.target = source({15.0, 8.0});
    scene.noise.interferers.push_back(source({-10.0, 4.0}));
    scene.noise.interfererShare = 0.4;
    scene.snrDb = 3.0;
    scene.seed = 11;
    const sim::SiteRender a = sim::renderSite(scene);
    CHECK(a.snrDb == doctest::Approx(3.0).epsilon(1e-9));
    CHECK(10.0 * std::log10(sim::power(a.target) / sim::power(a.noise)) == doctest::Approx(3.0).epsilon(1e-9));
    REQUIRE(a.interleaved.size() == 4 * scene.samples);
    double mix = 0.0;
    for (std::size_t i = 0; i < scene.samples; ++i) {
        for (std::size_t m = 0; m < 4; ++m) {
            const double v = a.target[m][i] + a.noise[m][i];
            CHECK(a.interleaved[i * 4 + m] == doctest::Approx(v).epsilon(1e-6));
            mix += v * v;
        }
    }
    CHECK(std::sqrt(mix / (4.0 * scene.samples)) == doctest::Approx(scene.outputRms).epsilon(1e-9));
    CHECK(std::isfinite(a.directToReverberantDb));
    const sim::SiteRender again = sim::renderSite(scene);
    CHECK(again.interleaved == a.interleaved);
    scene.seed = 12;
    CHECK(sim::renderSite(scene).interleaved != a.interleaved);
}
