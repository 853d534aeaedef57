// SPDX-License-Identifier: MIT
#pragma once
// Fixed-size Eigen aliases: the only Eigen types firmware code may use.
#if defined(__GNUC__) && defined(__OPTIMIZE_SIZE__) && !defined(EIGEN_STRONG_INLINE)
// At -Os GCC leaves Eigen's expression templates (a 2-vector's difference, its assignment) as
// calls, a large share of a route plan's instructions on the MCU. Forced inline they fold into
// a few float operations; the arithmetic, and so host/MCU bit-exactness, is the same.
#define EIGEN_STRONG_INLINE inline __attribute__((always_inline))
#endif
#include <Eigen/Core>

namespace earshot {

using Vec2f = Eigen::Matrix<float, 2, 1>;
using Vec4f = Eigen::Matrix<float, 4, 1>;
using Mat2f = Eigen::Matrix<float, 2, 2>;

/// State of the augmented unicycle: position [m], forward speed [m/s], heading [rad].
struct UnicycleState {
    float x = 0.0f;
    float y = 0.0f;
    float v = 0.0f;
    float theta = 0.0f;

    [[nodiscard]] Vec2f position() const { return Vec2f(x, y); }
};

}  // namespace earshot
