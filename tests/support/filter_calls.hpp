// SPDX-License-Identifier: MIT
#pragma once
// The safety filter's in-place calls returned by value, so a test can write
// `const auto out = support::step(filter, world, in);` (no 1.3 KB stack limit on the host).
#include "earshot/safety/filter_inputs.hpp"
#include "earshot/safety/filter_outputs.hpp"
#include "earshot/safety/safety_filter.hpp"
#include "earshot/safety/world.hpp"

namespace support {

/// SafetyFilter::step into a fresh FilterOutputs.
inline earshot::safety::FilterOutputs step(earshot::safety::SafetyFilter& filter, const earshot::safety::World& world,
                                           const earshot::safety::FilterInputs& inputs) {
    earshot::safety::FilterOutputs out;
    filter.step(world, inputs, out);
    return out;
}

/// SafetyFilter::evaluate (no fault counting) into a fresh FilterOutputs.
inline earshot::safety::FilterOutputs evaluate(const earshot::safety::SafetyFilter& filter,
                                               const earshot::safety::World& world,
                                               const earshot::safety::FilterInputs& inputs) {
    earshot::safety::FilterOutputs out;
    filter.evaluate(world, inputs, out);
    return out;
}

}  // namespace support
