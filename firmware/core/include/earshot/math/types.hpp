// SPDX-License-Identifier: MIT
#pragma once
// Fixed-size Eigen aliases: the only Eigen types firmware code may use.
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
