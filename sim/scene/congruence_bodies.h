#pragma once
// The congruence criterion's preparation of a scene's two bodies (Scene::congruence), done once when the
// scene is built:
//  - the fixed body's signed distance field (voxel/distance/signed_distance_field.h) from its surface
//    (Scene::fixed_surface_W, put in the fixed grid frame F), exact within the band
//    [−kFieldInsideMm, cartilage_mm + kFieldOutsidePastLayerMm];
//  - the moving body's surface samples (voxel/contact/surface_samples.h) in its grid frame M;
//  - the load direction: [load] direction, or by the facets rule — the area-weighted mean outward
//    normal Σ aᵢnᵢ / |Σ aᵢnᵢ| of the moving body's samples whose distance to the fixed surface at the
//    scanned pose is at most [load] facet_gap_mm (the samples of the facets that face the fixed body;
//    the normal points out of the moving body, towards the fixed one, the way the load pushes).
// Errors (user input: the scene names the field): a surface the field cannot be built from (open,
// non-manifold, inside out), a surface that does not match its voxel body, no moving sample within
// facet_gap_mm of the fixed body, or a load direction within 11.5° of the motion frame's horizontal
// plane (|d · vertical| < kMinLoadVertical: the load solve moves the body along d, and vertical is the
// translation it replaces in the optimised DOFs).

#include "sim/scene/scene.h"
#include "voxel/base/error.h"

namespace jointsynth {

/// The field's band reaches this far inside the fixed body (mm) ...
inline constexpr double kFieldInsideMm = 2.0;
/// ... and this far past the layer outside it (mm): the layer's samples within 1 mm beyond it feed the
/// load solve's model (sim/search/load_solve.h), with half a millimetre to spare.
inline constexpr double kFieldOutsidePastLayerMm = 1.5;
/// |d · vertical| below this is refused (the header).
inline constexpr double kMinLoadVertical = 0.2;

/// Prepares scene.congruence from the scene's bodies and surfaces (scene.spec's [congruence] and [load]),
/// on `threads` workers (bitwise the same whatever the count).
Expected<CongruenceBodies> PrepareCongruenceBodies(const Scene& scene, int threads);

}  // namespace jointsynth
