#include "sim/search/volume_constraint.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "voxel/base/demand.h"

namespace jointsynth {
namespace {

// Regula falsi with the Illinois rule for V(y) = level on [a, b], V(a) < level ≤ V(b). Stops when
// successive estimates differ by less than accuracy_mm, or |V − level| ≤ 1e-9·v0 (with a volume tolerance
// τ > 0: only when |V − level| ≤ τ·level). Returns y and V(y).
std::pair<double, double> RefineLevel(const std::function<double(double)>& V, double a, double va, double b,
                                      double vb, double level, double v0, double accuracy_mm,
                                      double volume_tolerance) {
  const double tol_v = volume_tolerance > 0 ? volume_tolerance * level : 1e-9 * v0;
  // With a volume tolerance the estimate must meet it: the y tests below use a negligible accuracy.
  if (volume_tolerance > 0) accuracy_mm = 1e-9;
  double y_best = b, v_best = vb;
  if (std::abs(vb - level) <= tol_v) return {b, vb};
  double fa = va - level, fb = vb - level;  // fa < 0 ≤ fb
  double previous = a;
  int side = 0;
  for (int it = 0; it < 200; ++it) {  // Illinois converges superlinearly: 200 is never reached
    const double y = (fb - fa) != 0 ? a - fa * (b - a) / (fb - fa) : 0.5 * (a + b);
    const double fy = V(y) - level;
    y_best = y;
    v_best = fy + level;
    if (std::abs(fy) <= tol_v || std::abs(y - previous) < accuracy_mm || std::abs(b - a) < accuracy_mm) break;
    previous = y;
    if (fy < 0) {
      a = y;
      fa = fy;
      if (side == -1) fb *= 0.5;  // Illinois: halve the stale end's value
      side = -1;
    } else {
      b = y;
      fb = fy;
      if (side == +1) fa *= 0.5;
      side = +1;
    }
  }
  return {y_best, v_best};
}

/// Step 1 of SolveVolumeConstraint: from y_start_mm, backs off by whole steps until `clear(V)`; false
/// when max_steps are not enough. y_base/v_base: the clear position and its V; when the start
/// overlapped, y_first_positive is the last overlapping position met (and have_positive is set).
template <class Volume, class Clear>
bool BackOff(const Volume& V, const Clear& clear, double y_start_mm, double step, int max_steps, double& y_base,
             double& v_base, double& y_first_positive, bool& have_positive) {
  y_base = y_start_mm;
  v_base = V(y_base);
  if (clear(v_base)) return true;
  for (int k = 1; k <= max_steps; ++k) {
    const double y = y_start_mm - k * step;
    const double v = V(y);
    if (clear(v)) {
      y_first_positive = y_start_mm - (k - 1) * step;  // the last overlapping position met
      have_positive = true;
      y_base = y;
      v_base = v;
      return true;
    }
  }
  return false;
}

/// Step 4: the first V > 0 position by bisection between `zero` (V = 0) and `positive` (V > 0), to
/// accuracy_mm.
template <class Volume>
double BisectFirstContact(const Volume& V, double zero, double positive, double accuracy_mm) {
  // At most 200 halvings (a double interval is exhausted after ~1100 at worst, but a tiny
  // accuracy_mm would otherwise loop for ever once the midpoint equals an end).
  for (int it = 0; it < 200 && std::abs(positive - zero) >= accuracy_mm; ++it) {
    const double mid = 0.5 * (zero + positive);
    if (mid == zero || mid == positive) break;
    if (V(mid) > 0)
      positive = mid;
    else
      zero = mid;
  }
  return positive;
}

}  // namespace

VolumeConstraintResult SolveVolumeConstraint(const std::function<double(double)>& volume,
                                             double y_start_mm, const VolumeConstraintOptions& options) {
  JOINTSYNTH_DEMAND(options.step_mm != 0 && options.maximum_mm > 0 && options.accuracy_mm > 0);
  JOINTSYNTH_DEMAND(options.v0_mm3 > 0);
  VolumeConstraintResult result;
  const auto V = [&](double y) {
    ++result.evaluations;
    return volume(y);
  };
  const double step = options.step_mm;
  // Steps are counted, not accumulated, so that positions are exact multiples of the step from
  // their base and do not drift with round-off.
  // Checked conversion: the scene reader bounds maximum_mm / |step_mm| (at most 10^6), but a caller
  // passing options directly must not overflow the int (undefined behaviour) either.
  const double steps_wanted = std::floor(options.maximum_mm / std::abs(step) + 1e-9);
  if (!(steps_wanted <= kMaxVolumeSearchSteps)) {
    result.reason = "maximum_mm / |step_mm| makes more than " + std::to_string(kMaxVolumeSearchSteps) +
                    " search steps";
    return result;
  }
  const int max_steps = static_cast<int>(steps_wanted);

  // 1. Back off until there is no overlap, or (ε > 0) until V is below the level ε·V0: only that
  //    level and V0 need to lie ahead.
  const double level = options.noncontact_fraction * options.v0_mm3;
  const auto clear = [&](double v) { return options.noncontact_fraction > 0 ? v < level : v == 0; };
  double y_base = 0, v_base = 0;
  double y_first_positive = 0;
  bool have_positive = false;
  if (!BackOff(V, clear, y_start_mm, step, max_steps, y_base, v_base, y_first_positive, have_positive)) {
    result.reason = "the bodies still overlap after backing off maximum_mm from the start";
    return result;
  }

  // 2. Bracket V0, remembering the last V = 0 and the first V > 0 positions along the way.
  double y_last_zero = y_base;
  double y_lo = y_base, v_lo = v_base, y_hi = 0, v_hi = 0;
  bool bracketed = false;
  bool any_positive_ahead = false;
  // For noncontact_fraction ε > 0: the stepping positions just below and at/above ε·V0.
  double y_below_level = y_base, v_below_level = v_base, y_at_level = 0, v_at_level = 0;
  bool level_found = false;
  for (int k = 1; k <= max_steps; ++k) {
    const double y = y_base + k * step;
    const double v = V(y);
    if (v < level) {
      y_below_level = y;
      v_below_level = v;
    } else if (!level_found) {
      level_found = true;
      y_at_level = y;
      v_at_level = v;
    }
    if (v == 0) {
      y_last_zero = y;
    } else if (!any_positive_ahead) {
      any_positive_ahead = true;
      y_first_positive = y;
      have_positive = true;
    }
    if (v >= options.v0_mm3) {
      y_hi = y;
      v_hi = v;
      bracketed = true;
      break;
    }
    y_lo = y;
    v_lo = v;
  }
  if (!bracketed) {
    result.reason = have_positive ? "V0 is not reached within maximum_mm (the bodies touch but cannot overlap by V0)"
                                  : "the bodies never touch within maximum_mm";
    return result;
  }

  // 3. y_contact by regula falsi with the Illinois rule.
  const auto [y_c, v_c] = RefineLevel(V, y_lo, v_lo, y_hi, v_hi, options.v0_mm3, options.v0_mm3,
                                      options.accuracy_mm, options.volume_tolerance);

  double positive = y_first_positive;
  if (options.noncontact_fraction > 0) {
    // 4'. y_noncontact where V = ε·V0, bracketed by the stepping positions around that level.
    JOINTSYNTH_DEMAND(level_found && v_below_level < level);
    positive = RefineLevel(V, y_below_level, v_below_level, y_at_level, v_at_level, level,
                           options.v0_mm3, options.accuracy_mm, options.volume_tolerance).first;
  } else {
    // 4. y_noncontact by bisection between the last V = 0 and the first V > 0 position.
    positive = BisectFirstContact(V, y_last_zero, positive, options.accuracy_mm);
  }

  result.feasible = true;
  result.y_contact_mm = y_c;
  result.volume_mm3 = v_c;
  result.y_noncontact_mm = positive;
  result.D_mm = std::abs(y_c - positive);
  return result;
}

namespace {

struct Point {
  double s = 0;  // travel along the press direction from y_start, mm
  double v = 0;
  double g = 0;  // dV/ds
};

enum class LevelStatus { kFound, kBackedOffTooFar, kTooFarAhead };

class NewtonSearch {
 public:
  NewtonSearch(const std::function<VolumeSample(double)>& volume, double y_start, const VolumeConstraintOptions& o,
               const std::function<double(double)>& clear_travel, int* evaluations)
      : volume_(volume), y_start_(y_start), dir_(o.step_mm > 0 ? 1.0 : -1.0), step_(std::abs(o.step_mm)),
        maximum_(o.maximum_mm), tolerance_(o.volume_tolerance), clear_travel_(clear_travel),
        evaluations_(evaluations) {}

  double y(double s) const { return y_start_ + dir_ * s; }

  Point At(double s) {
    ++*evaluations_;
    const VolumeSample sample = volume_(y(s));
    Point p{s, sample.volume_mm3, sample.slope_mm2 * dir_};
    seen_.push_back(p);
    if (p.v > 0) any_positive_ = true;
    return p;
  }

  // Safeguarded Newton for V(s) = level from `current` (already evaluated).
  LevelStatus Solve(double level, Point current, Point* found) {
    const double tol = tolerance_ * level;
    const double max_jump = 4 * step_;
    // Plain steps cover at most 2·maximum_mm; Newton and regula falsi converge in a few more.
    const int max_iterations = 100 + static_cast<int>(2 * maximum_ / step_);
    for (int it = 0; it < max_iterations; ++it) {
      if (std::abs(current.v - level) <= tol) {
        *found = current;
        return LevelStatus::kFound;
      }
      // The bracket from every point met: lo = furthest with V < level, hi = nearest with V ≥ level.
      const Point* lo = nullptr;
      const Point* hi = nullptr;
      for (const Point& p : seen_) {
        if (p.v < level) {
          if (!lo || p.s > lo->s) lo = &p;
        } else if (!hi || p.s < hi->s) {
          hi = &p;
        }
      }
      if (lo && hi && hi->s - lo->s < 1e-9) {  // y known to 1e-9 mm: the level lies within
        *found = std::abs(hi->v - level) <= std::abs(lo->v - level) ? *hi : *lo;
        return LevelStatus::kFound;
      }
      double next;
      bool clear_jump = false;  // a jump within the travel over which V stays 0: no overshoot
      if (current.g > 0) {
        next = current.s + (level - current.v) / current.g;
      } else {
        next = current.s + (current.v < level ? step_ : -step_);
        if (current.v < level && current.v == 0 && clear_travel_) {
          const double clear = clear_travel_(y(current.s));
          if (clear > step_) next = current.s + clear, clear_jump = true;
        }
      }
      // Ahead (towards more overlap) a Newton step is at most max_jump until the level is bracketed:
      // on a thin slope (the first touch, a smoothed tail) it would leap far past the level.
      // Backing off (V above the level) it is taken whole: V is non-decreasing, so wherever it
      // lands it either stays above the level or brackets it; it is only held to maximum_mm.
      if (!hi && !clear_jump) next = std::min(next, current.s + max_jump);
      if (lo && hi && !(next > lo->s && next < hi->s)) {
        const double w = hi->s - lo->s;
        const double rf = lo->s + (level - lo->v) / (hi->v - lo->v) * w;
        next = std::clamp(rf, lo->s + 0.05 * w, hi->s - 0.05 * w);
      }
      if (next < -maximum_) {
        if (current.s <= -maximum_) return LevelStatus::kBackedOffTooFar;
        next = -maximum_;  // evaluated there; still above the level, the next pass reports it
      }
      if (next > maximum_) return LevelStatus::kTooFarAhead;
      current = At(next);
    }
    // Not reached with a monotone V; the closest point met stands.
    *found = current;
    return LevelStatus::kFound;
  }

  bool any_positive() const { return any_positive_; }

 private:
  const std::function<VolumeSample(double)>& volume_;
  double y_start_, dir_, step_, maximum_, tolerance_;
  const std::function<double(double)>& clear_travel_;
  int* evaluations_;
  std::vector<Point> seen_;
  bool any_positive_ = false;
};

}  // namespace

VolumeConstraintResult SolveVolumeConstraintNewton(const std::function<VolumeSample(double)>& volume,
                                                   double y_start_mm, const VolumeConstraintOptions& options,
                                                   const std::function<double(double)>& clear_travel) {
  JOINTSYNTH_DEMAND(options.step_mm != 0 && options.maximum_mm > 0);
  JOINTSYNTH_DEMAND(options.v0_mm3 > 0 && options.volume_tolerance > 0);
  JOINTSYNTH_DEMAND(options.noncontact_fraction > 0 && options.noncontact_fraction < 1);
  VolumeConstraintResult result;
  NewtonSearch search(volume, y_start_mm, options, clear_travel, &result.evaluations);
  const auto infeasible = [&](LevelStatus status) {
    result.reason = status == LevelStatus::kBackedOffTooFar
                        ? "the bodies still overlap after backing off maximum_mm from the start"
                    : search.any_positive() ? "V0 is not reached within maximum_mm (the bodies touch but cannot overlap by V0)"
                                            : "the bodies never touch within maximum_mm";
    return result;
  };
  Point contact;
  LevelStatus status = search.Solve(options.v0_mm3, search.At(0), &contact);
  if (status != LevelStatus::kFound) return infeasible(status);
  const double level = options.noncontact_fraction * options.v0_mm3;
  // A quadratic V = a·s² through (contact.s, V0) with slope g there: V = level at s − 2V0/g·(1 − √ε).
  // Taken whole (backing off, as in Solve), held to maximum_mm from the start.
  double back = contact.g > 0 ? 2 * contact.v / contact.g * (1 - std::sqrt(options.noncontact_fraction))
                              : std::abs(options.step_mm);
  back = std::min(back, contact.s + options.maximum_mm);
  Point noncontact;
  status = search.Solve(level, search.At(contact.s - back), &noncontact);
  if (status != LevelStatus::kFound) return infeasible(status);
  result.feasible = true;
  result.y_contact_mm = search.y(contact.s);
  result.volume_mm3 = contact.v;
  result.y_noncontact_mm = search.y(noncontact.s);
  result.D_mm = std::abs(result.y_contact_mm - result.y_noncontact_mm);
  return result;
}

}  // namespace jointsynth
