// SPDX-License-Identifier: MIT
#pragma once
// What the solver and its row kernels share (private to qp2.cpp). The solver's two inner loops,
// "find the next row the point violates" and "narrow the interval on a line by the kept rows",
// run over the rows through one of two kernels with the same arithmetic: PortableRows, one row
// at a time (the MCU's), and SseRows, four rows per step (x86-64 hosts). Each lane does the same
// IEEE operations in the same order, and ties go to the lowest row index as in the sequential
// loop, so the two give bit-identical results; a unit test holds them to that, which keeps the
// SIL host and the MCU bit-exact. A kernel provides:
//   prepare(rows, count, zero2)   reads or transposes the rows; false if any is non-finite or huge
//   nx(i), ny(i), offset(i), norm2(i)
//   firstViolated(from, x, y, skip), mostViolated(x, y), narrow(active, line, range)
// Included by one translation unit only, so everything stays inlinable there.
namespace earshot::qp {
namespace {

constexpr float kInfinity = 3.0e38f;

// Box sides encoded as negative "row" indices for vertex tracking.
constexpr int kNoBound = -1;
constexpr int kBoxLowerX = -2;
constexpr int kBoxUpperX = -3;
constexpr int kBoxLowerY = -4;
constexpr int kBoxUpperY = -5;

/// The interval [lo, hi] of t on the line p0 + t d, and which row or box side set each end.
struct Interval {
    float lo = -kInfinity;
    float hi = kInfinity;
    int loBy = kNoBound;
    int hiBy = kNoBound;
};

/// The line a move lands on, in the parametrisation the kernels narrow: z = p0 + t d.
struct Line {
    float p0x;
    float p0y;
    float dx;
    float dy;
    float parallelScale;  ///< par^2 |d|^2: row j is parallel when (n_j . d)^2 <= this |n_j|^2
    float feasibility2;   ///< feas^2
    float zero2;          ///< zeroNorm^2: rows with |n_j|^2 <= this constrain no line
};

}  // namespace
}  // namespace earshot::qp
