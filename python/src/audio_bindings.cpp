// SPDX-License-Identifier: MIT
// earshot.Detector: the product's jackhammer detectors (paper, robust, energy) over numpy audio.
// float32 and int16 arrays are read in place; one hop state (or report) per completed hop is
// written straight into the returned array.
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <variant>

#include "bindings.hpp"
#include "earshot/audio/energy_detector.hpp"
#include "earshot/audio/hop_report.hpp"
#include "earshot/audio/limits.hpp"
#include "earshot/audio/paper_detector.hpp"
#include "earshot/audio/robust_detector.hpp"

namespace earshot_py {
namespace {

namespace audio = earshot::audio;

/// An integer argument in [lo, hi]; ValueError otherwise.
long integer(py::handle v, const char* name, long lo, long hi) {
    return static_cast<long>(integerArg(v, name, lo, hi));
}

std::string text(py::handle v, const char* name) {
    if (!PyUnicode_Check(v.ptr())) raiseValue(std::string(name) + " must be a string");
    return v.cast<std::string>();
}

class Detector {
public:
    Detector(const std::string& kind, int rateHz) : kind_(kind) {
        if (rateHz < audio::kMinSampleRateHz || rateHz > audio::kMaxSampleRateHz) {
            raiseValue("unsupported sample rate " + std::to_string(rateHz) + " Hz (the detectors take " +
                       std::to_string(audio::kMinSampleRateHz) + "-" + std::to_string(audio::kMaxSampleRateHz) +
                       " Hz)");
        }
        if (kind == "paper") {
            audio::DetectorConfig c;
            c.sampleRateHz = rateHz;
            det_ = std::make_unique<audio::PaperDetector>(c);
        } else if (kind == "robust") {
            audio::RobustConfig c;
            c.sampleRateHz = rateHz;
            det_ = std::make_unique<audio::RobustDetector>(c);
        } else if (kind == "energy") {
            audio::EnergyConfig c;
            c.sampleRateHz = rateHz;
            det_ = std::make_unique<audio::EnergyDetector>(c);
        } else {
            raiseValue("detector must be paper, robust or energy, got '" + kind + "'");
        }
    }

    /// The states (reports == false, uint8) or reports of the hops the samples complete.
    py::array process(py::handle samples, const std::string& nan, bool reports) {
        if (nan != "raise" && nan != "fault") raiseValue("nan must be 'raise' or 'fault', got '" + nan + "'");
        if (samples.is_none()) raiseValue("samples must be a 1-D float32, float64 or int16 array, not None");
        py::array a;
        if (py::isinstance<py::array>(samples)) {
            a = py::reinterpret_borrow<py::array>(samples);
        } else {
            a = py::array_t<float, py::array::forcecast>::ensure(samples);
            if (!a) raiseValue("samples must be a 1-D float32, float64 or int16 array");
        }
        if (a.ndim() != 1) {
            raiseValue("samples must be 1-D (mono), got " + std::to_string(a.ndim()) + " dimensions");
        }
        const char kind = a.dtype().kind();
        const bool isInt16 = kind == 'i' && a.itemsize() == 2;
        const bool isFloat = kind == 'f' && (a.itemsize() == 4 || a.itemsize() == 8);
        if (!isInt16 && !isFloat) {
            raiseValue("samples must be a float32, float64 or int16 array, got dtype " +
                       std::string(py::str(a.dtype())));
        }
        if (a.size() > (1LL << 30)) raiseValue("samples: at most 2^30 samples per call");  // before any copy
        if (isInt16) {
            a = py::array_t<std::int16_t, py::array::c_style | py::array::forcecast>::ensure(
                a);  // no copy if contiguous
        } else {
            a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);  // float64: converted
        }
        const int count = static_cast<int>(a.size());
        if (!isInt16 && nan == "raise") {
            const auto* x = static_cast<const float*>(a.data());
            for (int i = 0; i < count; ++i) {
                if (!std::isfinite(x[i])) {
                    raiseValue("samples[" + std::to_string(i) + "] is not a finite float32 (NaN, infinity or " +
                               "beyond float32's range; pass nan='fault' to feed it to the detector's fail-safe)");
                }
            }
        }
        const int hop = hopSamples();
        const py::ssize_t hops = (static_cast<py::ssize_t>(fill_) + count) / hop;
        fill_ = static_cast<int>((static_cast<py::ssize_t>(fill_) + count) % hop);
        if (reports) {
            py::array_t<audio::HopReport> out(hops);
            audio::HopReport* dst = out.mutable_data();
            audio::HopReport* const end = dst + hops;
            feed(a, isInt16, count, [&](const audio::HopReport& r) {
                if (dst != end) *dst++ = r;
            });
            checkFilled(dst == end);
            return out;
        }
        py::array_t<std::uint8_t> out(hops);
        std::uint8_t* dst = out.mutable_data();
        std::uint8_t* const end = dst + hops;
        feed(a, isInt16, count, [&](const audio::HopReport& r) {
            if (dst != end) *dst++ = r.state;
        });
        checkFilled(dst == end);
        return out;
    }

    py::array_t<std::uint8_t> noteMissing(py::handle count) {
        const long samples = integer(count, "samples", 0, 1L << 30);
        const int hop = hopSamples();
        const long hops = (fill_ + samples) / hop;
        fill_ = static_cast<int>((fill_ + samples) % hop);
        py::array_t<std::uint8_t> out(hops);
        std::uint8_t* dst = out.mutable_data();
        std::uint8_t* const end = dst + hops;
        std::visit(
            [&](auto& d) {
                d->noteMissing(static_cast<int>(samples), [&](const audio::HopReport& r) {
                    if (dst != end) *dst++ = r.state;
                });
            },
            det_);
        checkFilled(dst == end);
        return out;
    }

    void reset() {
        std::visit([](auto& d) { d->reset(); }, det_);
        fill_ = 0;
    }

    [[nodiscard]] int hopSamples() const {
        return std::visit([](const auto& d) { return d->hopSamples(); }, det_);
    }
    [[nodiscard]] int sampleRateHz() const {
        return std::visit([](const auto& d) { return d->sampleRateHz(); }, det_);
    }
    [[nodiscard]] std::uint32_t faultCount() const {
        return std::visit([](const auto& d) { return d->faultCount(); }, det_);
    }
    [[nodiscard]] const std::string& kind() const { return kind_; }

private:
    /// The hops a call completes are counted beforehand (fill_ mirrors the detector's framing);
    /// writes never pass that count, and a different count would be a broken invariant.
    static void checkFilled(bool exact) {
        if (!exact) throw std::runtime_error("earshot.Detector: hop count differs from the framing (internal error)");
    }

    template <class Sink>
    void feed(const py::array& a, bool isInt16, int count, Sink&& sink) {
        std::visit(
            [&](auto& d) {
                if (isInt16) {
                    d->process(static_cast<const std::int16_t*>(a.data()), count, sink);
                } else {
                    d->process(static_cast<const float*>(a.data()), count, sink);
                }
            },
            det_);
    }

    std::string kind_;
    std::variant<std::unique_ptr<audio::PaperDetector>, std::unique_ptr<audio::RobustDetector>,
                 std::unique_ptr<audio::EnergyDetector>>
        det_;
    int fill_ = 0;  ///< samples of the hop being filled (the detectors' own count, mirrored)
};

}  // namespace

void bindAudio(py::module_& m) {
    PYBIND11_NUMPY_DTYPE_EX(audio::HopReport, endSample, "end_sample", state, "state", snrDb, "snr_db", periodicity,
                            "periodicity", impulsiveness, "impulsiveness", score, "score", fault, "fault", rms, "rms",
                            floorRms, "floor_rms", shape, "shape");
    py::class_<Detector>(m, "Detector", "A jackhammer detector of the product (docs/audio.md), streaming.")
        .def(py::init([](py::handle kind, py::handle rate) {
                 // Any integer: an out-of-range rate gets the product's message.
                 return std::make_unique<Detector>(text(kind, "kind"),
                                                   static_cast<int>(integer(rate, "rate", 1, 1L << 30)));
             }),
             py::arg("kind") = "robust", py::arg("rate") = 16000,
             "Detector(kind='robust', rate=16000): kind 'paper', 'robust' or 'energy'; rate 8000..48000 Hz")
        .def(
            "process",
            [](Detector& d, py::handle samples, py::handle nan) { return d.process(samples, text(nan, "nan"), false); },
            py::arg("samples"), py::kw_only(), py::arg("nan") = "raise",
            "process(samples) -> uint8 array: the state (0/1) of every hop the samples complete. samples: 1-D "
            "float32 (full scale 1) or int16, read in place; float64 is converted. Non-finite samples raise "
            "ValueError unless nan='fault' (then they are the detector's fault hops, as in the product).")
        .def(
            "process_reports",
            [](Detector& d, py::handle samples, py::handle nan) { return d.process(samples, text(nan, "nan"), true); },
            py::arg("samples"), py::kw_only(), py::arg("nan") = "raise",
            "process_reports(samples) -> structured array of the hops' reports (end_sample, state, snr_db, "
            "periodicity, impulsiveness, score, fault, rms, floor_rms, shape)")
        .def("note_missing", &Detector::noteMissing, py::arg("samples"),
             "samples that never arrived: their hops are fault hops; returns the states of the hops completed")
        .def("reset", &Detector::reset)
        .def_property_readonly("kind", &Detector::kind)
        .def_property_readonly("rate", &Detector::sampleRateHz)
        .def_property_readonly("hop_samples", &Detector::hopSamples)
        .def_property_readonly("fault_count", &Detector::faultCount, "fault hops so far");
}

}  // namespace earshot_py
