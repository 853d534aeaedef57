// SPDX-License-Identifier: MIT
#pragma once
// Shared pieces of the Python bindings (module `earshot._earshot`): one bind function per
// submodule, and the argument readers every binding uses at the boundary. A reader checks the
// shape, the dtype and that every value is finite (also once narrowed to float32, the product's
// type) and raises ValueError naming the argument otherwise, before any product code runs.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <string>

namespace earshot_py {

namespace py = pybind11;

void bindFilter(py::module_& m);
void bindQp(py::module_& m);
void bindAudio(py::module_& m);
void bindSim(py::module_& m);
void bindSweep(py::module_& m);

/// Raises ValueError with `message` (one line).
[[noreturn]] void raiseValue(const std::string& message);

/// A float matrix argument read in place: a native-byte-order float64 or float32 ndarray of any
/// strides is not copied; anything else (lists, tuples, integer or byte-swapped arrays) is
/// converted to float64 once.
class FloatMatrix {
public:
    /// Reads `obj` as an (n, c) matrix with minCols <= c <= maxCols and n <= maxRows (a 1-D
    /// array of c values is one row; None and an empty sequence are no rows). `name` is used in
    /// messages.
    FloatMatrix(py::handle obj, const char* name, int minCols, int maxCols, int maxRows);
    /// Reads `obj` as a vector of exactly `size` values.
    FloatMatrix(py::handle obj, const char* name, int size);

    [[nodiscard]] int rows() const { return rows_; }
    [[nodiscard]] int cols() const { return cols_; }
    /// Element (r, c), or element r of a vector (c = 0), as float32.
    [[nodiscard]] float at(int r, int c = 0) const { return values_[static_cast<std::size_t>(r * cols_ + c)]; }

private:
    void read(py::handle obj, const char* name, int minCols, int maxCols, int maxRows, bool vector);
    void store(int index, double value, const char* name);

    static constexpr int kMaxValues = 256;  ///< enough for every caller: rows * columns <= 160
    float values_[kMaxValues];              // written before read: no per-call clearing of 1 KB
    int rows_ = 0;
    int cols_ = 0;
};

/// `obj` as a real numeric ndarray: native-byte-order float64 and float32 arrays as they are,
/// anything else (lists, integer or byte-swapped arrays) converted to float64; ValueError for bool, complex, object, string
/// and other non-real dtypes, and for what numpy cannot make a numeric array of.
[[nodiscard]] py::array realArray(py::handle obj, const std::string& name);

/// A finite float32 scalar argument (Python float or int, numpy scalar); ValueError otherwise.
[[nodiscard]] float finiteFloat(py::handle obj, const char* name);

/// An integer argument (Python int or numpy integer, not bool) in [lo, hi]; ValueError otherwise.
[[nodiscard]] long long integerArg(py::handle obj, const char* name, long long lo, long long hi);

}  // namespace earshot_py
