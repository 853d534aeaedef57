// SPDX-License-Identifier: MIT
#pragma once
// Error-free float arithmetic for the solver's vertex refinement (private to qp2.cpp).
namespace earshot::qp {
namespace {

// Error-free transformations (Dekker/Knuth), exact under IEEE float with no FMA contraction.
struct FloatPair {
    float hi;
    float lo;
};

[[nodiscard]] FloatPair twoSum(float a, float b) {
    const float s = a + b;
    const float bb = s - a;
    return {s, (a - (s - bb)) + (b - bb)};
}

[[nodiscard]] FloatPair twoProduct(float a, float b) {
    constexpr float kSplitter = 4097.0f;  // 2^12 + 1 splits a 24-bit significand in halves
    const float p = a * b;
    const float ca = kSplitter * a;
    const float ah = ca - (ca - a);
    const float al = a - ah;
    const float cb = kSplitter * b;
    const float bh = cb - (cb - b);
    const float bl = b - bh;
    return {p, ((ah * bh - p) + ah * bl + al * bh) + al * bl};
}

/// a*b - c*d to about one rounding, even under cancellation (Kahan's 2x2 determinant trick).
[[nodiscard]] float differenceOfProducts(float a, float b, float c, float d) {
    const FloatPair x = twoProduct(a, b);
    const FloatPair y = twoProduct(c, d);
    const FloatPair s = twoSum(x.hi, -y.hi);
    return s.hi + (s.lo + (x.lo - y.lo));
}

}  // namespace
}  // namespace earshot::qp
