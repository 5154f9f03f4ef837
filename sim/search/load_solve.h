#pragma once
// The congruence criterion's load solve: at a pose of the free DOFs, the moving body's translation τ
// along the load direction d is solved so that the elastic layer carries the load,
//   F(τ) = ∂U/∂τ = W/k                       (voxel/contact/winkler_layer.h; mm³ per unit stiffness)
// the root nearest first touch: F = 0 until the layer is first touched (min s = h, at τ_touch) and
// the root is sought in [τ_touch, τ_touch + maximum_mm]. A load never carried there is an
// infeasible pose (reason "load_not_carried"), as is a body that never touches the layer within
// travel_mm of the start ("no_contact_along_load"); never a NaN.
//
// Each exact evaluation (one pass over the moving body's samples near the layer) also returns every
// such sample's distance s, slope ∇s·d and curvature dᵀHd along d, from which the solver builds the
// local model s_i(τ + δ) ≈ s_i + (∇s_i·d)·δ + ½(dᵀH_i d)·δ² and
//   F_model(δ) = Σ a_i e'(h − s_i(δ)) (−(∇s_i·d) − (dᵀH_i d)·δ)   (e: the layer's energy density),
// solves F_model = W from its own first touch (Newton inside a bracket grown from first touch, so the
// model's first root), and evaluates exactly there. The model is exact to third order in δ, so a
// warm-started solve takes two exact evaluations; the answer is always an exact evaluation with
// |F − W| ≤ tolerance·W. Without contact at the start the body approaches by the smallest gap
// min(s) − h (s is 1-Lipschitz, so the step cannot pass first touch) until the layer is touched.
//
// Everything here is one-dimensional and knows nothing of poses or voxels; the contact evaluator
// (sim/search/contact_evaluator.h) supplies the evaluations. Tests: tests/sim/search/load_solve_test.cc
// (a sphere on a Winkler layer over a plane, where F = πRδ² exactly; non-monotone and never-carried
// loads).

#include <functional>
#include <string>
#include <vector>

#include "voxel/contact/winkler_layer.h"

namespace jointsynth {

/// One exact evaluation at τ.
struct LoadEvaluation {
  double load_mm3 = 0;      // F(τ)
  double slope_mm2 = 0;     // F'(τ) = ∂²U/∂τ²
  double min_gap_mm = 0;    // min over samples of s − h (> 0: the layer is not touched)
  std::vector<LayerSampleAlong> along;  // the samples with s < h + along_reach (the model)
};

struct LoadSolveOptions {
  double load_mm3 = 0;       // W/k > 0
  WinklerLayer layer;        // the onset (each sample carries its thickness h; first touch: s = h)
  double maximum_mm = 5.0;   // the bracket's length past first touch
  double travel_mm = 20.0;   // how far along d the body may approach from the start before touching
  double tolerance = 1e-7;   // relative: |F − W| ≤ tolerance·W
  int max_evaluations = 24;  // exact evaluations
};

struct LoadSolveResult {
  bool feasible = false;
  std::string reason;       // "load_not_carried", "no_contact_along_load", "load_solve_not_converged"
  double tau_mm = 0;        // the balance, relative to the start
  double touch_tau_mm = 0;  // first touch (min s = h) by the final evaluation's model
  double approach_mm = 0;   // tau − touch_tau ≥ 0: D's analogue
  double residual_mm3 = 0;  // F(tau) − W at the final evaluation
  int evaluations = 0;
};

/// Evaluates exactly at τ (relative to the start), filling `along`.
using LoadFunction = std::function<LoadEvaluation(double tau_mm)>;

/// Solves F(τ) = W from τ = 0 (the header). The last call of `f` is at the returned tau_mm (feasible
/// or not), so the caller's state (its last evaluation) belongs to the answer.
LoadSolveResult SolveLoad(const LoadFunction& f, const LoadSolveOptions& options);

/// The model's first touch: the smallest δ at which the quadratic of a sample that closes on the layer
/// along d (−∇s·d ≥ 0.2) reaches s = h (δ ≤ 0 when one is already inside the layer); +inf when none
/// closes the gap. Samples whose surface runs nearly along d slide into the layer from the side and
/// would put first touch arbitrarily far back; they are left out.
double ModelFirstTouch_mm(const std::vector<LayerSampleAlong>& along);
/// F_model(δ) and its derivative (the header).
std::pair<double, double> ModelLoad(const std::vector<LayerSampleAlong>& along, const WinklerLayer& layer, double delta_mm);

}  // namespace jointsynth
