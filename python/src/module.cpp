// SPDX-License-Identifier: MIT
// The extension module earshot._earshot: the submodules' bindings and the argument readers they
// share (bindings.hpp). The pure Python package `earshot` re-exports it (python/earshot).
#include <cmath>
#include <cstdio>
#include <string>

#include "bindings.hpp"

#include <bit>

namespace earshot_py {

void raiseValue(const std::string& message) {
    // One line, whole: names taken from the caller (dict keys, controller names) may hold line
    // breaks or NUL bytes, which would split or cut the message.
    std::string line;
    line.reserve(message.size());
    for (const char c : message) {
        if (c == '\n') {
            line += "\\n";
        } else if (c == '\r') {
            line += "\\r";
        } else if (c == '\0') {
            line += "\\0";
        } else {
            line += c;
        }
    }
    throw py::value_error(line);
}

namespace {

std::string shapeText(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) {
        s += (i ? ", " : "") + std::to_string(a.shape(i));
    }
    return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string colsText(int minCols, int maxCols) {
    return minCols == maxCols ? std::to_string(minCols) : std::to_string(minCols) + " or " + std::to_string(maxCols);
}

/// v as a short decimal for messages.
std::string numberText(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

}  // namespace

void FloatMatrix::store(int index, double value, const char* name) {
    const float f = static_cast<float>(value);
    if (!std::isfinite(f)) {
        std::string where = name;
        if (cols_ > 1) {
            where += "[" + std::to_string(index / cols_) + ", " + std::to_string(index % cols_) + "]";
        } else {
            where += "[" + std::to_string(index) + "]";
        }
        raiseValue(where + (std::isfinite(value) ? " = " + numberText(value) + " is beyond float32's range"
                                                 : " is not finite (" + numberText(value) + ")"));
    }
    values_[index] = f;
}

FloatMatrix::FloatMatrix(py::handle obj, const char* name, int minCols, int maxCols, int maxRows) {
    read(obj, name, minCols, maxCols, maxRows, false);
}

FloatMatrix::FloatMatrix(py::handle obj, const char* name, int size) { read(obj, name, size, size, 1, true); }

void FloatMatrix::read(py::handle obj, const char* name, int minCols, int maxCols, int maxRows, bool vector) {
    const std::string what = name;
    if (obj.is_none()) {
        if (vector) {
            raiseValue(what + " must be " + std::to_string(minCols) + " numbers, not None");
        }
        return;
    }
    // Fast path for a short list or tuple of numbers (a state, a target): no array is made.
    if (vector && (PyList_Check(obj.ptr()) || PyTuple_Check(obj.ptr()))) {
        const py::sequence seq = py::reinterpret_borrow<py::sequence>(obj);
        const auto n = static_cast<int>(seq.size());
        if (n != minCols) {
            raiseValue(what + " must have " + std::to_string(minCols) + " values, got " + std::to_string(n));
        }
        cols_ = 1;
        rows_ = n;
        for (int i = 0; i < n; ++i) {
            PyObject* item = PySequence_Fast_GET_ITEM(seq.ptr(), i);
            double v = 0.0;
            if (PyFloat_CheckExact(item)) {
                v = PyFloat_AS_DOUBLE(item);
            } else {
                v = PyFloat_AsDouble(item);
                if (v == -1.0 && PyErr_Occurred()) {
                    PyErr_Clear();
                    raiseValue(what + "[" + std::to_string(i) + "] is not a number");
                }
            }
            store(i, v, name);
        }
        return;
    }
    const py::array array = realArray(obj, what);
    const py::ssize_t size = array.size();
    int rows = 0;
    int cols = 0;
    if (vector) {
        if (array.ndim() != 1 || size != minCols) {
            raiseValue(what + " must have shape (" + std::to_string(minCols) + ",), got " + shapeText(array));
        }
        rows = static_cast<int>(size);
        cols = 1;
    } else if (size == 0 &&
               (array.ndim() == 1 || (array.ndim() == 2 && array.shape(1) >= minCols && array.shape(1) <= maxCols))) {
        rows = 0;  // (0,) or (0, c): no rows
        cols = minCols;
    } else if (array.ndim() == 1 && size >= minCols && size <= maxCols) {
        rows = 1;
        cols = static_cast<int>(size);
    } else if (array.ndim() == 2 && array.shape(1) >= minCols && array.shape(1) <= maxCols) {
        if (array.shape(0) > maxRows) {
            raiseValue(what + " has " + std::to_string(array.shape(0)) + " rows, at most " + std::to_string(maxRows) +
                       " are supported");
        }
        rows = static_cast<int>(array.shape(0));
        cols = static_cast<int>(array.shape(1));
    } else {
        raiseValue(what + " must have shape (n, " + colsText(minCols, maxCols) + "), got " + shapeText(array));
    }
    if (rows * cols > kMaxValues) {
        raiseValue(what + " has too many values");  // (no caller asks for more than fit)
    }
    rows_ = rows;
    cols_ = cols;
    const auto* base = static_cast<const char*>(array.data());
    const py::ssize_t s0 = array.ndim() >= 1 ? array.strides(0) : 0;
    const py::ssize_t s1 = array.ndim() >= 2 ? array.strides(1) : 0;
    const bool wide = array.itemsize() == 8;
    for (int r = 0; r < rows; ++r) {
        for (int c = 0; c < cols; ++c) {
            const py::ssize_t offset = vector || array.ndim() == 1 ? (r * cols + c) * s0 : r * s0 + c * s1;
            const char* p = base + offset;
            double v = 0.0;
            if (wide) {
                v = *reinterpret_cast<const double*>(p);
            } else {
                v = static_cast<double>(*reinterpret_cast<const float*>(p));
            }
            store(r * cols + c, v, name);
        }
    }
}

py::array realArray(py::handle obj, const std::string& name) {
    if (py::isinstance<py::array>(obj)) {
        const auto array = py::reinterpret_borrow<py::array>(obj);
        const char kind = array.dtype().kind();
        if (kind != 'f' && kind != 'i' && kind != 'u') {
            raiseValue(name + " must be a real numeric array, got dtype " + std::string(py::str(array.dtype())));
        }
        // Read in place only in the machine's byte order; a byte-swapped array is converted below.
        const char order = py::detail::array_descriptor_proxy(array.dtype().ptr())->byteorder;
        const bool native = order != (std::endian::native == std::endian::little ? '>' : '<');
        if (kind == 'f' && (array.itemsize() == 8 || array.itemsize() == 4) && native) {
            return array;
        }
    } else if (PyUnicode_Check(obj.ptr()) || PyBytes_Check(obj.ptr())) {
        raiseValue(name + " must be numbers, not a string");
    }
    // Lists, tuples, integer or float16 arrays: converted once to float64.
    py::array converted = py::array_t<double, py::array::forcecast>::ensure(obj);
    if (!converted) {
        raiseValue(name + " must be a numeric array");
    }
    if (converted.dtype().kind() != 'f') {
        raiseValue(name + " must be a numeric array");
    }
    return converted;
}

float finiteFloat(py::handle obj, const char* name) {
    double v = 0.0;
    if (PyFloat_CheckExact(obj.ptr())) {
        v = PyFloat_AS_DOUBLE(obj.ptr());
    } else {
        if (PyBool_Check(obj.ptr()) || PyUnicode_Check(obj.ptr()) || PyBytes_Check(obj.ptr())) {
            raiseValue(std::string(name) + " must be a number");
        }
        v = PyFloat_AsDouble(obj.ptr());
        if (v == -1.0 && PyErr_Occurred()) {
            PyErr_Clear();
            raiseValue(std::string(name) + " must be a number");
        }
    }
    const float f = static_cast<float>(v);
    if (!std::isfinite(f)) {
        raiseValue(std::string(name) + (std::isfinite(v) ? " = " + numberText(v) + " is beyond float32's range"
                                                         : " is not finite (" + numberText(v) + ")"));
    }
    return f;
}

long long integerArg(py::handle obj, const char* name, long long lo, long long hi) {
    const std::string range = std::to_string(lo) + ".." + std::to_string(hi);
    if (PyBool_Check(obj.ptr()) || !PyIndex_Check(obj.ptr())) {
        raiseValue(std::string(name) + " must be an integer in " + range);
    }
    const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(obj.ptr()));
    if (!index) {
        PyErr_Clear();
        raiseValue(std::string(name) + " must be an integer in " + range);
    }
    int overflow = 0;
    const long long x = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
    if (overflow != 0 || x < lo || x > hi) {
        raiseValue(std::string(name) + " must be an integer in " + range);
    }
    return x;
}

}  // namespace earshot_py

PYBIND11_MODULE(_earshot, m) {
    m.doc() = "Earshot's C++ product code (safety filter, QP, detectors, simulator, sweep) for Python";
    m.attr("__version__") = EARSHOT_VERSION;
    earshot_py::bindFilter(m);
    earshot_py::bindQp(m);
    earshot_py::bindAudio(m);
    earshot_py::bindSim(m);
    earshot_py::bindSweep(m);
}
