#include "sim/search/axis_fit.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "voxel/base/demand.h"

namespace jointsynth {

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// The rotation angle of R in [0, π], accurate for small angles too (from the quaternion).
double RotationAngle(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return 2 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

// The angle between two lines with unit directions a and b, in [0, π/2].
double LineAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), std::abs(a.dot(b)));
}

// Minimises |A y − b| for a symmetric positive semi-definite 2×2 A; the least-norm y if singular.
Eigen::Vector2d SolveSymmetric2(const Eigen::Matrix2d& A, const Eigen::Vector2d& b) {
  return Eigen::JacobiSVD<Eigen::Matrix2d>(A, Eigen::ComputeFullU | Eigen::ComputeFullV).solve(b);
}

AxisLine MakeLine(const Eigen::Vector3d& direction_W, const Eigen::Vector3d& point_W_mm,
                  const AnatomicalFrame& frame) {
  AxisLine line;
  line.direction_W = OrientAnatomically(direction_W, frame);
  line.point_W_mm = point_W_mm;
  InclinationDeviation(line.direction_W, frame, &line.inclination_deg, &line.deviation_deg);
  line.valid = true;
  return line;
}

}  // namespace

HelicalAxis FiniteHelicalAxis(const Eigen::Isometry3d& from_W, const Eigen::Isometry3d& to_W,
                              const Eigen::Vector3d& reference_W_mm, double min_angle_rad) {
  const Eigen::Isometry3d X = to_W * from_W.inverse(Eigen::Isometry);
  const Eigen::Matrix3d R = X.linear();
  const Eigen::Vector3d t = X.translation();
  HelicalAxis axis;
  const Eigen::Quaterniond q(R);
  // Eigen's AngleAxis convention: angle in [0, π], the axis flipped with the quaternion's sign.
  const double vec_norm = q.vec().norm();
  axis.angle_rad = 2 * std::atan2(vec_norm, std::abs(q.w()));
  if (!(axis.angle_rad >= min_angle_rad) || vec_norm == 0) {
    axis.point_W_mm = reference_W_mm;
    axis.translation_mm = t.norm();
    return axis;
  }
  const Eigen::Vector3d n = (q.w() < 0 ? Eigen::Vector3d(-q.vec()) : Eigen::Vector3d(q.vec())) / vec_norm;
  axis.direction_W = n;
  axis.translation_mm = n.dot(t);
  // The axis point closest to the origin, c ⟂ n, solves (I − R)c = t⊥ (Rodrigues):
  // c = ½·(t⊥ + cot(θ/2)·n × t).
  const Eigen::Vector3d t_perp = t - axis.translation_mm * n;
  const double cot_half = std::cos(axis.angle_rad / 2) / std::sin(axis.angle_rad / 2);
  const Eigen::Vector3d c = 0.5 * (t_perp + cot_half * n.cross(t));
  axis.point_W_mm = c + n.dot(reference_W_mm - c) * n;
  axis.valid = true;
  return axis;
}

Eigen::Vector3d OrientAnatomically(const Eigen::Vector3d& direction_W, const AnatomicalFrame& frame) {
  const double a = direction_W.dot(frame.anterior_W);
  const double s = direction_W.dot(frame.superior_W);
  const double m = direction_W.dot(frame.medial_W);
  const bool flip = a < 0 || (a == 0 && (s < 0 || (s == 0 && m < 0)));
  return flip ? Eigen::Vector3d(-direction_W) : direction_W;
}

void InclinationDeviation(const Eigen::Vector3d& direction_W, const AnatomicalFrame& frame,
                          double* inclination_deg, double* deviation_deg) {
  JOINTSYNTH_DEMAND(inclination_deg != nullptr && deviation_deg != nullptr);
  JOINTSYNTH_DEMAND(direction_W.allFinite() && direction_W.norm() > 0);
  constexpr double kTol = 1e-6;
  JOINTSYNTH_DEMAND(std::abs(frame.superior_W.norm() - 1) < kTol && std::abs(frame.anterior_W.norm() - 1) < kTol &&
                    std::abs(frame.medial_W.norm() - 1) < kTol);
  JOINTSYNTH_DEMAND(std::abs(frame.superior_W.dot(frame.anterior_W)) < kTol &&
                    std::abs(frame.superior_W.dot(frame.medial_W)) < kTol &&
                    std::abs(frame.anterior_W.dot(frame.medial_W)) < kTol);
  const Eigen::Vector3d d = OrientAnatomically(direction_W.normalized(), frame);
  const double s = d.dot(frame.superior_W);
  const double a = d.dot(frame.anterior_W);
  const double m = d.dot(frame.medial_W);
  *inclination_deg = std::atan2(s, std::hypot(a, m)) * kRadToDeg;
  *deviation_deg = std::atan2(m, a) * kRadToDeg;
}

AxisLine MeanHelicalAxis(const std::vector<HelicalAxis>& axes, const Eigen::Vector3d& reference_W_mm,
                         const AnatomicalFrame& frame) {
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  int valid = 0;
  for (const HelicalAxis& axis : axes) {
    if (!axis.valid) continue;
    S += axis.angle_rad * axis.direction_W * axis.direction_W.transpose();
    ++valid;
  }
  if (valid == 0) return {};
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(S);
  const Eigen::Vector3d n = eigen.eigenvectors().col(2);
  Eigen::Matrix<double, 3, 2> B;  // orthonormal basis of the plane ⟂ n
  B << eigen.eigenvectors().col(0), eigen.eigenvectors().col(1);
  // min Σ θ_k |P_k (ref + B y − c_k)|², P_k = I − n_k n_kᵀ.
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  for (const HelicalAxis& axis : axes) {
    if (!axis.valid) continue;
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - axis.direction_W * axis.direction_W.transpose();
    A += axis.angle_rad * B.transpose() * P * B;
    b += axis.angle_rad * B.transpose() * P * (axis.point_W_mm - reference_W_mm);
  }
  return MakeLine(n, reference_W_mm + B * SolveSymmetric2(A, b), frame);
}

AxisFit FitAxis(const std::vector<Eigen::Isometry3d>& motions_W, const Eigen::Vector3d& reference_W_mm,
                const AnatomicalFrame& frame, double min_angle_rad) {
  AxisFit fit;
  const size_t count = motions_W.size();
  for (size_t k = 0; k + 1 < count; ++k) {
    fit.per_step.push_back(FiniteHelicalAxis(motions_W[k], motions_W[k + 1], reference_W_mm, min_angle_rad));
    if (fit.per_step.back().valid) ++fit.valid_steps;
  }
  fit.mean_of_steps = MeanHelicalAxis(fit.per_step, reference_W_mm, frame);
  if (count < 2) return fit;

  // Direction: the null vector of M = Σ_{i<j} (R_ij − I)ᵀ(R_ij − I) = Σ (2I − R_ij − R_ijᵀ).
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  double max_angle = 0;
  for (size_t i = 0; i < count; ++i) {
    for (size_t j = i + 1; j < count; ++j) {
      const Eigen::Matrix3d R = motions_W[j].linear() * motions_W[i].linear().transpose();
      M += 2 * Eigen::Matrix3d::Identity() - R - R.transpose();
      max_angle = std::max(max_angle, RotationAngle(R));
    }
  }
  fit.total_rotation_deg = max_angle * kRadToDeg;
  if (!(max_angle >= min_angle_rad)) return fit;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(M);
  const Eigen::Vector3d n = eigen.eigenvectors().col(0);
  Eigen::Matrix<double, 3, 2> B;  // orthonormal basis of the plane ⟂ n
  B << eigen.eigenvectors().col(1), eigen.eigenvectors().col(2);

  // Point: c = ref + B y minimising Σ |(I − R_ij)c − P t_ij|², P = I − n nᵀ.
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - n * n.transpose();
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < count; ++i) {
    for (size_t j = i + 1; j < count; ++j) {
      const Eigen::Matrix3d R = motions_W[j].linear() * motions_W[i].linear().transpose();
      const Eigen::Vector3d t = motions_W[j].translation() - R * motions_W[i].translation();
      const Eigen::Matrix<double, 3, 2> J = (Eigen::Matrix3d::Identity() - R) * B;
      A += J.transpose() * J;
      b += J.transpose() * (P * t - (Eigen::Matrix3d::Identity() - R) * reference_W_mm);
    }
  }
  const AxisLine line = MakeLine(n, reference_W_mm + B * SolveSymmetric2(A, b), frame);
  fit.direction_W = line.direction_W;
  fit.point_W_mm = line.point_W_mm;
  fit.inclination_deg = line.inclination_deg;
  fit.deviation_deg = line.deviation_deg;

  double sum_sq = 0;
  for (const HelicalAxis& axis : fit.per_step) {
    if (axis.valid) sum_sq += std::pow(LineAngle(axis.direction_W, fit.direction_W), 2);
  }
  fit.dispersion_deg = fit.valid_steps > 0 ? std::sqrt(sum_sq / fit.valid_steps) * kRadToDeg : 0.0;
  fit.valid = true;
  return fit;
}

}  // namespace jointsynth
