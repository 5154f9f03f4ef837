#pragma once
// Stability as output: how much a synthesised path moves when the model's uncertain inputs move.
//
// The variants of a scene (StabilityVariants), each the scene with one change:
//  - the congruence criterion: the layer ± 0.5 mm — the layer that fills the scanned joint space made
//    0.5 mm thicker or thinner everywhere ("thickness_offset_mm+0.5", "thickness_offset_mm-0.5"), or a
//    uniform layer's thickness h ± 0.5 mm ("cartilage_mm+0.5", "cartilage_mm-0.5"; h − 0.5 only while
//    it stays ≥ 0.1 mm) — and the load × 2 and ÷ 2 ("load_mm3*2", "load_mm3/2");
//  - the volume-constraint criteria (Hamilton's f = A/D, the contact area): V0 × 2 and ÷ 2 ("v0_mm3*2",
//    "v0_mm3/2"), the volume's counterpart of the load;
//  - every criterion: the start pose (motion.initial) moved by +0.3 mm or −0.3 mm along each free
//    translation and by +1° or −1° about each free rotation, one DOF at a time ("initial.roll+1deg").
// The band of a variant is the largest difference of a rotational DOF (roll, pitch, yaw; degrees)
// between its path and the base path over the steps (PathBand_deg), or, for the in-vivo comparison,
// over the measured frames' interpolated predictions (sim/invivo/invivo.h). A step (frame) that one of
// the two paths cannot predict counts kUnpredictedBandDeg. The stability band is the largest band of
// any variant; a prediction whose band exceeds kStableBandDeg is reported as unstable.
//
// Each variant is a whole new path from the scene's start, run like the base path (the same stepped
// values, lead-in and threads), so a run with stability costs one path per variant more.

#include <algorithm>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "sim/scene/scene.h"
#include "sim/search/path_search.h"
#include "voxel/base/error.h"
#include "voxel/support/format.h"

namespace jointsynth {

/// A prediction whose band exceeds this is called unstable (degrees).
inline constexpr double kStableBandDeg = 1.0;
/// The band charged to a step or frame that the base or the variant path cannot predict (degrees).
inline constexpr double kUnpredictedBandDeg = 180.0;
/// The start-pose perturbations per free DOF.
inline constexpr double kStabilityShiftMm = 0.3;
inline constexpr double kStabilityShiftDeg = 1.0;

struct StabilityVariant {
  std::string name;  // e.g. "load_mm3*2", "initial.roll-1deg"
  SceneSpec spec;    // the scene with that one change
};

/// The variants of `spec` (the header), in a fixed order.
std::vector<StabilityVariant> StabilityVariants(const SceneSpec& spec);

/// max over steps k and rotational DOFs of |variant[k] − base[k]| in degrees; both paths step the same
/// values (pre: the same sizes). A step feasible in one path only counts kUnpredictedBandDeg.
double PathBand_deg(const std::vector<StepRecord>& base, const std::vector<StepRecord>& variant);

struct StabilityVariantResult {
  std::string name;
  std::vector<StepRecord> steps;  // its path
  double band_deg = 0;
  int infeasible_steps = 0;
};

struct StabilityResult {
  std::vector<StabilityVariantResult> variants;
  double band_deg = 0;  // the largest variant band
  bool stable() const { return band_deg <= kStableBandDeg; }
  bool stopped = false;  // search.stop_requested ended it before its last variant: nothing to report
};

/// The variants whose band exceeds kStableBandDeg, largest band first (equal bands in the given order),
/// each as "name band deg" with two decimals: "thickness_offset_mm+0.5 9.33 deg, load_mm3/2 9.18 deg";
/// empty when none does. What the unstable verdicts of simulate and invivo name. `Variant` is any type
/// with `name` and `band_deg` (StabilityVariantResult, InvivoStabilityVariant).
template <class Variant>
std::string UnstableVariantsText(const std::vector<Variant>& variants) {
  std::vector<const Variant*> above;
  for (const Variant& v : variants)
    if (v.band_deg > kStableBandDeg) above.push_back(&v);
  std::stable_sort(above.begin(), above.end(), [](const Variant* a, const Variant* b) { return a->band_deg > b->band_deg; });
  std::string text;
  for (const Variant* v : above) {
    if (!text.empty()) text += ", ";
    text += v->name + " " + FormatFixed(v->band_deg, 2) + " deg";
  }
  return text;
}

struct StabilityOptions {
  PathSearchOptions search;  // threads and evaluator options for every variant's path (on_step ignored);
                             // its stop_requested, asked before each variant and each step, ends the run
                             // (StabilityResult::stopped)
  /// After each variant's path (index, count, the variant's name), e.g. for a progress line.
  std::function<void(size_t done, size_t total, const std::string& name)> on_variant;
};

/// Runs every variant of base.spec's path (base.spec.motion is the path's stepped range) and measures
/// its band against `base_steps` with PathBand_deg. Each variant's scene is built again (BuildScene:
/// a congruence layer's thickness sets its distance field's band). An Error when a variant's scene
/// cannot be built, naming the variant.
Expected<StabilityResult> RunStability(const Scene& base, const std::vector<StepRecord>& base_steps,
                                       const StabilityOptions& options);

/// Writes into the run folder `dir` (each file atomically): stability.json (the band, the threshold
/// and per variant its name, band and infeasible steps), stability.csv (`variant,step,x_mm,…,yaw_deg`:
/// the base path as variant "base", then every variant's path; empty pose fields where infeasible) and
/// plots/stability.svg (roll, pitch and yaw against the step: the base path and every variant).
/// Returns the files written.
Expected<std::vector<std::filesystem::path>> WriteStabilityFiles(const std::filesystem::path& dir, const Scene& scene,
                                                                 const std::vector<StepRecord>& base_steps,
                                                                 const StabilityResult& result);

}  // namespace jointsynth
