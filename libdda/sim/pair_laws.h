#pragma once
// Contact properties per pair of materials for a run (StepParams::laws, sim/step.h): the scene's
// default set and pairs (BLK version 3 `contact A B`) under the run control's penalty,
// shear_stiffness_ratio and per-pair `contact A B ...` overrides (docs/run-control.md).
#include "model/run_control.h"
#include "model/scene.h"
#include "sim/step.h"

namespace dda {

/// One set of joint properties under the run control's penalty and shear_stiffness_ratio.
PairLaw resolve_law(const ContactProperties& c, const RunControl& rc);

/// Fills p.laws, p.pair_law, p.materials, p.body_material and p.terrain_material; leaves them
/// empty when the scene has one set and the run control overrides no pair (then every contact
/// uses the one set, bit for bit as before pairs existed).
void resolve_pair_laws(const Scene& scene, const RunControl& rc, StepParams& p);

}  // namespace dda
