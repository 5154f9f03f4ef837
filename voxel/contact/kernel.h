#pragma once
// The thesis's parabolic overlap kernel (docs/method.md#overlap-volume, thesis §4.3.2 "Intersect").
//
// p is the parabola through (0, 1), (1, 0) and (s, ½) with s = √(1 − √2/2) ≈ 0.541196:
//   p(d) = 1 + b·d + a·d² for d < 1, and 0 otherwise (d in voxel units),
//   a = (s − ½)/(s² − s) ≈ −0.165910681,  b = −1 − a ≈ −0.834089319.

#include <cmath>

namespace jointsynth {

struct ParabolicKernel {
  static double S() { return std::sqrt(1.0 - std::sqrt(2.0) / 2.0); }
  static double A() {
    const double s = S();
    return (s - 0.5) / (s * s - s);
  }
  static double B() { return -1.0 - A(); }

  /// Distances are compared against the one-voxel reach with this tolerance (docs/method.md#voxel-conventions): "within
  /// one voxel" means d ≤ 1 + kReachTolerance. Without it, h = 0.1 mm turns exact touches into misses.
  static constexpr double kReachTolerance = 1e-9;

  /// p(d) for a distance d ≥ 0 in voxel units; exactly 0 for d ≥ 1.
  static double Value(double d) {
    if (d >= 1.0) return 0.0;
    static const double a = A(), b = B();
    return 1.0 + b * d + a * d * d;
  }
};

}  // namespace jointsynth
