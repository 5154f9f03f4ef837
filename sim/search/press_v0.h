#pragma once
// The press rule for V0 (scenes/real/README.md, "V0"), measured with the contact evaluator on the
// scene's own volume model (thesis kernel or the robust smooth V, as the scene's method says):
//   d₀ = the press at first overlap: the moving body lowered along the motion frame's −vertical
//        from the scanned (zero) pose until V > 0, found by the V0 search's own first-touch
//        bisection (sim/search/volume_constraint.h, step 4) to 1 µm; d₀ < 0 when the bones already
//        overlap in the scanned pose and must be lifted apart;
//   V0 = V at the press d₀ + press_past_contact_mm (the rule's 1 mm: about the 0.6–1.2 mm joint space
//        the missing cartilage would fill), at the scanned orientation.
// The scene's own v0_mm3 plays no part. Deterministic: one evaluator, one thread.
// Errors: the bones never touch within the scene's maximum_mm (contact_volume) of the scanned pose.

#include "sim/scene/joint_scene.h"
#include "sim/scene/scene.h"
#include "voxel/base/error.h"

namespace jointsynth {

Expected<PressMeasurement> MeasurePressV0(const Scene& scene, double press_past_contact_mm);

}  // namespace jointsynth
