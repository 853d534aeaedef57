// SPDX-License-Identifier: MIT
#pragma once
// MuJoCo solver options of the generated world (mjcf_world.cpp), chosen for accuracy and speed.
//
// Integrator: Euler (semi-implicit) at the 2.5 ms default step. MuJoCo 2.2's "implicit"
// integrator treats the wheel servo's velocity gain implicitly but the contact forces
// explicitly, so in a hard acceleration the wheels creep against the floor and the chassis runs
// ahead of the speed its wheels roll at: 0.2 s into a 0.1 s-lag step, 45 % ahead at a 5 ms step
// and 15 % at 1 ms (without motor inertia), still 1 cm ahead after 0.5 s with it. Euler with the
// servo explicit agrees with Euler at 0.5 ms to 2 mm over that step; RK4 at 5 ms agrees as well
// but costs 4 model evaluations per step (about twice Euler at 2.5 ms). The step is half of the
// simulator's 5 ms observer sub-interval (exact sub-interval ends) and keeps the explicit servo
// stable: timestep kv / (wheel + motor inertia) = 1.1 < 2 (mjcf_world.cpp rejects >= 1.8).
//
// Solver: Newton converges in 1-3 iterations here (a handful of contacts, 8 degrees of
// freedom); 10 bounds a hard impact, and 1e-6 is far below the contact softness.
namespace hal::host::mujoco_options {

inline constexpr const char* kIntegrator = "Euler";
inline constexpr int kSolverIterations = 10;
inline constexpr double kSolverTolerance = 1e-6;

}  // namespace hal::host::mujoco_options
