#include "sim/volume_constraint.h"

#include <cmath>

#include "voxel/demand.h"

namespace jointsynth {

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
  const int max_steps = static_cast<int>(std::floor(options.maximum_mm / std::abs(step) + 1e-9));

  // 1. Back off until there is no overlap.
  double y_base = y_start_mm;
  double v_base = V(y_base);
  double y_first_positive = 0;
  bool have_positive = false;
  if (v_base > 0) {
    int k = 1;
    for (; k <= max_steps; ++k) {
      const double y = y_start_mm - k * step;
      const double v = V(y);
      if (v == 0) {
        y_first_positive = y_start_mm - (k - 1) * step;  // the last overlapping position met
        have_positive = true;
        y_base = y;
        v_base = 0;
        break;
      }
    }
    if (k > max_steps) {
      result.reason = "the bodies still overlap after backing off maximum_mm from the start";
      return result;
    }
  }

  // 2. Bracket V0, remembering the last V = 0 and the first V > 0 positions along the way.
  double y_last_zero = y_base;
  double y_lo = y_base, v_lo = v_base, y_hi = 0, v_hi = 0;
  bool bracketed = false;
  bool any_positive_ahead = false;
  for (int k = 1; k <= max_steps; ++k) {
    const double y = y_base + k * step;
    const double v = V(y);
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
  const double tol_v = 1e-9 * options.v0_mm3;
  double y_c = y_hi, v_c = v_hi;
  if (std::abs(v_hi - options.v0_mm3) > tol_v) {
    double a = y_lo, fa = v_lo - options.v0_mm3;  // fa < 0
    double b = y_hi, fb = v_hi - options.v0_mm3;  // fb ≥ 0
    double previous = a;
    int side = 0;
    for (int it = 0; it < 200; ++it) {
      const double y = (fb - fa) != 0 ? a - fa * (b - a) / (fb - fa) : 0.5 * (a + b);
      const double fy = V(y) - options.v0_mm3;
      y_c = y;
      v_c = fy + options.v0_mm3;
      if (std::abs(fy) <= tol_v || std::abs(y - previous) < options.accuracy_mm ||
          std::abs(b - a) < options.accuracy_mm)
        break;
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
  }

  // 4. y_noncontact by bisection between the last V = 0 and the first V > 0 position.
  double zero = y_last_zero, positive = y_first_positive;
  while (std::abs(positive - zero) >= options.accuracy_mm) {
    const double mid = 0.5 * (zero + positive);
    if (V(mid) > 0)
      positive = mid;
    else
      zero = mid;
  }

  result.feasible = true;
  result.y_contact_mm = y_c;
  result.volume_mm3 = v_c;
  result.y_noncontact_mm = positive;
  result.D_mm = std::abs(y_c - positive);
  return result;
}

}  // namespace jointsynth
