#pragma once
// The loads on the obstacles (Scene::obstacles, fixed blocks) summed after each accepted step
// (Simulation::step; docs/obstacles.md).
#include <vector>

#include "contact/contact.h"
#include "sim/simulation_state.h"
#include "sim/step.h"

namespace dda {

/// Adds one accepted step of length dt ending at time + dt: per obstacle (contacts whose block_j
/// is blocks + k) the force of its closed contacts, the impulse, the peak and the striking blocks.
void add_obstacle_loads(std::vector<ObstacleLoad>& loads, const std::vector<ContactRecord>& records, size_t blocks,
                        const StepParams& p, double time, double dt);

}  // namespace dda
