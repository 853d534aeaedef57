// SPDX-License-Identifier: MIT
#include "earshot/app/loop_config.hpp"

namespace earshot::app {

void growRobot(LoopConfig& config, float marginM) {
    if (!(marginM > 0.0f)) {
        return;
    }
    for (int i = 0; i < config.obstacles.size(); ++i) {
        config.obstacles[i].radiusM += marginM;
    }
    for (int i = 0; i < config.walls.size(); ++i) {
        config.walls[i].clearanceM += marginM;
    }
}

}  // namespace earshot::app
