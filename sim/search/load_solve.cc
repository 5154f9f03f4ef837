#include "sim/search/load_solve.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "voxel/base/demand.h"

namespace jointsynth {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// The model's bracket grows from first touch in steps doubling from this length (mm).
constexpr double kFirstModelStepMm = 1e-3;
// Newton iterations on the model inside its bracket; the model is cheap, exactness comes from the
// exact evaluation that follows.
constexpr int kModelIterations = 60;
// An approach without contact moves at least this far per evaluation (mm).
constexpr double kMinApproachMm = 1e-4;
// Samples closing on the layer slower than this along d (|∇s·d| < 0.2: the surfaces within about 12°
// of parallel to the load) do not define first touch (ModelFirstTouch_mm).
constexpr double kMinClosingRate = 0.2;
// A model first touch this close ahead (mm) counts as touching: the root is sought from there.
constexpr double kTouchedMm = 1e-9;

// The model's first root of F_model = W in [touch, touch + maximum]; nullopt when F_model stays below W.
std::optional<double> ModelFirstRoot(const std::vector<LayerSampleAlong>& along, const WinklerLayer& layer, double W,
                                     double touch, double maximum_mm) {
  double lo = touch, hi = kInf;
  for (double step = kFirstModelStepMm;; step *= 2) {
    const double at = std::min(touch + step, touch + maximum_mm);
    if (ModelLoad(along, layer, at).first >= W) {
      hi = at;
      break;
    }
    lo = at;
    if (at >= touch + maximum_mm) return std::nullopt;
  }
  // Safeguarded Newton in [lo, hi] (F(lo) < W ≤ F(hi)).
  double x = hi;
  for (int i = 0; i < kModelIterations; ++i) {
    const auto [F, dF] = ModelLoad(along, layer, x);
    const double r = F - W;
    if (r == 0) return x;
    if (r < 0) lo = x; else hi = x;
    double next = dF > 0 ? x - r / dF : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - x) <= 1e-14 * (1 + std::abs(x)) || hi - lo <= 1e-15) return next;
    x = next;
  }
  return x;
}

}  // namespace

double ModelFirstTouch_mm(const std::vector<LayerSampleAlong>& along) {
  double touch = kInf;
  for (const LayerSampleAlong& s : along) {
    const double gap = s.distance_mm - s.thickness_mm;  // > 0: not yet in the layer
    const double g = s.slope, c = s.curvature_mm;
    // A sample whose surface runs nearly along d (it closes by less than kMinClosingRate mm per mm of
    // travel) does not meet the layer along d: it slides into it from the side, may lie in it for any
    // travel, and carries almost none of the load. It does not set first touch.
    if (-g < kMinClosingRate) continue;
    const double D = g * g - 2.0 * c * gap;
    if (D < 0) continue;               // its quadratic never reaches the layer
    const double den = std::sqrt(D) - g;
    if (!(den > 0)) continue;          // it does not enter along +d
    touch = std::min(touch, 2.0 * gap / den);
  }
  return touch;
}

std::pair<double, double> ModelLoad(const std::vector<LayerSampleAlong>& along, const WinklerLayer& layer,
                                    double delta_mm) {
  // F and F' side by side in one SSE2 register, added lane by lane: the same additions in the same
  // order as two scalar sums. (With two scalars GCC 12 packs them into a pair on the stack and reloads
  // it at every compressed sample; the register form takes 21% less time to find a root, measured on
  // 1,337 of Norm_01's load models.)
#if defined(__SSE2__)
  __m128d sums = _mm_setzero_pd();  // {F, dF}
#else
  double F = 0, dF = 0;
#endif
  for (const LayerSampleAlong& s : along) {
    const double sd = s.distance_mm + delta_mm * (s.slope + 0.5 * s.curvature_mm * delta_mm);
    const double p = s.thickness_mm - sd;
    if (!(p > 0)) continue;
    const double g = s.slope + s.curvature_mm * delta_mm;  // ds/dδ
    const double pressure = layer.Pressure(p);
    const double force = s.area_mm2 * pressure * (-g);
    const double slope = s.area_mm2 * (layer.Stiffness(p) * g * g - pressure * s.curvature_mm);
#if defined(__SSE2__)
    sums = _mm_add_pd(sums, _mm_set_pd(slope, force));
#else
    F += force;
    dF += slope;
#endif
  }
#if defined(__SSE2__)
  return {_mm_cvtsd_f64(sums), _mm_cvtsd_f64(_mm_unpackhi_pd(sums, sums))};
#else
  return {F, dF};
#endif
}

LoadSolveResult SolveLoad(const LoadFunction& f, const LoadSolveOptions& o) {
  JOINTSYNTH_DEMAND(o.load_mm3 > 0 && o.maximum_mm > 0 && o.tolerance > 0);
  const double W = o.load_mm3;
  LoadSolveResult r;
  double tau = 0;
  LoadEvaluation e = f(tau);
  r.evaluations = 1;
  double lo = -kInf, hi = kInf;  // exact bracket: F(lo) < W < F(hi)
  const auto finish_infeasible = [&](const char* reason) {
    r.feasible = false;
    r.reason = reason;
    r.tau_mm = tau;
    return r;
  };
  while (true) {
    const double touch = ModelFirstTouch_mm(e.along);
    if (e.load_mm3 <= 0 && !(touch <= kTouchedMm)) {
      // Not touching: approach to the model's first touch, or (no sample near the layer) by the
      // smallest gap, which a 1-Lipschitz distance cannot close faster than the body moves.
      lo = tau;
      double step = std::isfinite(touch) ? touch : e.min_gap_mm;
      step = std::max(step, kMinApproachMm);
      if (!std::isfinite(step)) return finish_infeasible("no_contact_along_load");
      if (tau + step > o.travel_mm) return finish_infeasible("no_contact_along_load");
      tau += step;
    } else {
      const double residual = e.load_mm3 - W;
      r.residual_mm3 = residual;
      r.touch_tau_mm = tau + (std::isfinite(touch) ? std::min(touch, 0.0) : 0.0);
      if (std::abs(residual) <= o.tolerance * W) break;
      if (residual < 0) lo = std::max(lo, tau); else hi = std::min(hi, tau);
      // Past the bracket's end without the load: not carried.
      if (residual < 0 && tau - r.touch_tau_mm >= o.maximum_mm) return finish_infeasible("load_not_carried");
      const double touch_delta = std::isfinite(touch) ? touch : 0.0;
      const std::optional<double> root = ModelFirstRoot(e.along, o.layer, W, touch_delta, o.maximum_mm);
      double next = root ? tau + *root : tau + (touch_delta + o.maximum_mm);
      if (!root && residual > 0) next = 0.5 * (std::isfinite(lo) ? lo : tau - o.maximum_mm) + 0.5 * tau;
      if (!(next > lo && next < hi)) {
        next = std::isfinite(lo) && std::isfinite(hi) ? 0.5 * (lo + hi)
               : std::isfinite(hi)                    ? hi - std::max(1e-3, 0.5 * std::abs(hi - tau))
                                                      : lo + std::max(1e-3, 0.5 * std::abs(tau - lo));
      }
      if (next == tau) break;  // the bracket cannot be split further: the best this arithmetic allows
      tau = next;
    }
    if (r.evaluations >= o.max_evaluations) return finish_infeasible("load_solve_not_converged");
    e = f(tau);
    ++r.evaluations;
  }
  r.feasible = true;
  r.tau_mm = tau;
  r.approach_mm = std::max(0.0, tau - r.touch_tau_mm);
  return r;
}

}  // namespace jointsynth
