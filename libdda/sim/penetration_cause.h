#pragma once
// What to tell the user when a step is forced because a contact is deeper than the penetration
// limit (sim/run_checks.h, the `forced_steps` warning): a contact pressed by a force N that its
// normal spring k holds only at N / k beyond the limit is not helped by a smaller time step.
#include <string>
#include <vector>

#include "model/scene.h"
#include "sim/step.h"

namespace dda {

/// The deepest closed contact of a try against its own penetration limit, as a sentence naming
/// its two bodies and their materials, N, k, N / k and the limit, and what to change (the pair's
/// normal_stiffness, with the value that holds N within half the limit). Empty when no closed
/// contact is beyond its limit.
std::string deep_contact_cause(const Scene& scene, const std::vector<ContactRecord>& contacts,
                               const std::vector<ContactTrial>& trials, const StepParams& p);

}  // namespace dda
