#pragma once
// A SignedDistanceField (voxel/distance/signed_distance_field.h) as the DistanceField the Winkler layer
// reads (voxel/contact/winkler_layer.h). It owns the field; the layer's tests read analytic fields
// through the same interface.

#include <utility>

#include "voxel/contact/winkler_layer.h"
#include "voxel/distance/signed_distance_field.h"

namespace jointsynth {

class SignedDistanceFieldView final : public DistanceField {
 public:
  explicit SignedDistanceFieldView(SignedDistanceField field) : field_(std::move(field)) {}
  DistanceSample Evaluate(const Eigen::Vector3d& p_F_mm, bool want_hessian) const override {
    return field_.Evaluate(p_F_mm, want_hessian);
  }
  double Distance_mm(const Eigen::Vector3d& p_F_mm) const override { return field_.Distance_mm(p_F_mm); }
  double DistanceLowerBound_mm(const Eigen::Vector3d& p_F_mm) const override {
    return field_.DistanceLowerBound_mm(p_F_mm);
  }
  double GradientBound() const override { return SignedDistanceField::kGradientBound; }
  double band_inside_mm() const override { return field_.band_inside_mm(); }
  double band_outside_mm() const override { return field_.band_outside_mm(); }
  const SignedDistanceField& field() const { return field_; }

 private:
  SignedDistanceField field_;
};

}  // namespace jointsynth
