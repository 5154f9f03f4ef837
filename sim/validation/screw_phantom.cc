#include "sim/validation/screw_phantom.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <system_error>

#include <nlohmann/json.hpp>

#include "sim/scene/scene_file.h"
#include "sim/search/path_search.h"
#include "voxel/support/atomic_file.h"
#include "voxel/support/format.h"
#include "voxel/support/hash.h"
#include "voxel/support/size_limits.h"
#include "voxel/imaging/volume_io.h"

namespace jointsynth {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr const char* kErrorFile = "phantom-joint";
constexpr double kMaxGrooveHalfAngleDeg = 175.0;

Error OptionError(const char* field, const std::string& message) {
  return Error{kErrorFile, 0, field, message};
}

// splitmix64: a fixed, platform-independent sequence per seed.
uint64_t NextSplitMix64(uint64_t* state) {
  const uint64_t z = SplitMix64(*state);
  *state += 0x9E3779B97F4A7C15ull;
  return z;
}

// The roll component of the rotation by theta about unit a (R = R_y(roll)·R_z(yaw)·R_x(pitch);
// the first column of R is (cos roll cos yaw, sin yaw, −sin roll cos yaw), as in WorldMotionToPose).
double RollOfAxisRotation(const Eigen::Vector3d& a, double theta) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(theta, a).toRotationMatrix();
  return std::atan2(-R(2, 0), R(0, 0));
}

// Solves roll(θ) = roll_rad on the branch through θ = 0 (see the header); nullopt if there is none
// with |θ| < 175°.
std::optional<double> SolveAxisAngle(const Eigen::Vector3d& a, double roll_rad) {
  if (roll_rad == 0) return 0.0;
  if (!(a.y() > 0) || !(std::abs(roll_rad) < M_PI / 2)) return std::nullopt;
  const double dir = roll_rad > 0 ? 1.0 : -1.0;
  // Scan outwards from 0, following roll(θ) continuously (unwrapped), to the first crossing.
  const double scan = 0.25 * kDeg;
  double lo = 0, f_lo = -roll_rad, roll_prev = 0;
  for (double t = scan; t < 175.0 * kDeg; t += scan) {
    const double theta = dir * t;
    double roll = RollOfAxisRotation(a, theta);
    roll = roll_prev + std::remainder(roll - roll_prev, 2 * M_PI);
    roll_prev = roll;
    const double f = roll - roll_rad;
    if ((f_lo < 0) != (f < 0) || f == 0) {
      // Bisect [lo, theta] to round-off. Within one scan step roll(θ) moves by less than π, so the
      // plain atan2 value unwrapped against the bracket's ends is continuous.
      double a_end = lo, b_end = theta, fa = f_lo;
      const double roll_ref = roll;
      for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (a_end + b_end);
        if (mid == a_end || mid == b_end) break;
        const double r = roll_ref + std::remainder(RollOfAxisRotation(a, mid) - roll_ref, 2 * M_PI);
        const double fm = r - roll_rad;
        if (fm == 0) return mid;
        if ((fa < 0) == (fm < 0)) {
          a_end = mid;
          fa = fm;
        } else {
          b_end = mid;
        }
      }
      // The end whose roll is nearer roll_rad.
      const double ra = RollOfAxisRotation(a, a_end) - roll_rad;
      const double rb = RollOfAxisRotation(a, b_end) - roll_rad;
      return std::abs(ra) <= std::abs(rb) ? a_end : b_end;
    }
    lo = theta;
    f_lo = f;
  }
  return std::nullopt;
}

Eigen::Isometry3d RotationAboutLine(const Eigen::Vector3d& a, const Eigen::Vector3d& c, double theta) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(theta, a).toRotationMatrix();
  X.translation() = c - X.linear() * c;
  return X;
}

// The joint's local frame and its solids (the header's definitions, boundaries included).
struct Geometry {
  ScrewKind kind;
  Eigen::Vector3d c, a, n, b;
  double g, w;
  // barrel
  double rho0, k, half_length;
  bool closed_upper = true;  // an end wall at s = +L/2 too
  // torus
  double ring, tube, arc_half_rad, groove_half_rad, cone_slope;  // cone_slope = tan A

  Eigen::Vector3d Local(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - c;
    return Eigen::Vector3d(d.dot(a), d.dot(n), d.dot(b));  // s, u, v
  }
  double Rho(double s) const { return rho0 - k * s * s; }
  double MovingRho(double s) const {
    const double slope = -2 * k * s;
    return Rho(s) - g * std::sqrt(1 + slope * slope);
  }
  // Angle about the axis from the lowest direction −n towards +b.
  static double Phi(double u, double v) { return std::atan2(v, -u); }

  bool InStatic(const Eigen::Vector3d& l) const {
    const double s = l.x(), u = l.y(), v = l.z();
    const double r = std::hypot(u, v);
    if (kind == ScrewKind::kBarrel) {
      const bool block = s >= -(half_length + w) && s <= half_length + (closed_upper ? w : 0) && u <= 0 &&
                         u >= -(rho0 + w) && std::abs(v) <= rho0 + w;
      const bool groove = std::abs(s) <= half_length && r <= Rho(s);
      return block && !groove;
    }
    const double d_ring = std::hypot(r - ring, s);
    return d_ring > tube && d_ring <= tube + w && r >= ring + s * cone_slope &&
           std::abs(Phi(u, v)) <= groove_half_rad;
  }
  bool InMoving(const Eigen::Vector3d& l) const {
    const double s = l.x(), u = l.y(), v = l.z();
    const double r = std::hypot(u, v);
    if (kind == ScrewKind::kBarrel) return std::abs(s) <= half_length - g && r <= MovingRho(s);
    return std::hypot(r - ring, s) <= tube - g && std::abs(Phi(u, v)) <= arc_half_rad;
  }
  // A box in local (s, u, v) coordinates that holds both solids.
  void LocalBounds(Eigen::Vector3d* lo, Eigen::Vector3d* hi) const {
    if (kind == ScrewKind::kBarrel) {
      *lo = Eigen::Vector3d(-(half_length + w), -(rho0 + w), -(rho0 + w));
      *hi = Eigen::Vector3d(half_length + (closed_upper ? w : 0), rho0, rho0 + w);
      return;
    }
    const double r_out = ring + tube + w, r_in = ring - tube - w;  // CheckOptions: r_in > 0
    const double phi = groove_half_rad;  // ≥ arc_half_rad
    const double u_max = std::cos(phi) >= 0 ? -r_in * std::cos(phi) : -r_out * std::cos(phi);
    const double v_max = phi >= M_PI / 2 ? r_out : r_out * std::sin(phi);
    *lo = Eigen::Vector3d(-(tube + w), -r_out, -v_max);
    *hi = Eigen::Vector3d(tube + w, u_max, v_max);
  }
};

// The groove surface that the moving body seats against, mm² (see the header's V0 rule).
double ShellArea_mm2(const Geometry& geo) {
  if (geo.kind == ScrewKind::kTorus) {
    // The half tube on the cone's side: its cross-section is the half circle centred on the direction
    // at angle A from the outward radial, so per radian of arc ∫_{−A−π/2}^{−A+π/2} r_t (R_t + r_t cos χ) dχ
    // = r_t (π R_t + 2 r_t cos A).
    const double cos_a = 1 / std::sqrt(1 + geo.cone_slope * geo.cone_slope);
    return geo.tube * (M_PI * geo.ring + 2 * geo.tube * cos_a) * 2 * geo.arc_half_rad;
  }
  // Half the barrel's lateral surface, π ∫ ρ √(1 + ρ'²) ds (Simpson), plus the half-disc end wall(s).
  const int n = 2000;
  const double hs = 2 * geo.half_length / n;
  double sum = 0;
  for (int i = 0; i <= n; ++i) {
    const double s = -geo.half_length + i * hs;
    const double slope = -2 * geo.k * s;
    const double f = geo.Rho(s) * std::sqrt(1 + slope * slope);
    sum += f * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
  }
  const double rho_end = geo.Rho(geo.half_length);
  return M_PI * sum * hs / 3 + (geo.closed_upper ? 2 : 1) * M_PI * rho_end * rho_end / 2;
}

nlohmann::ordered_json Vec(const Eigen::Vector3d& v) { return nlohmann::ordered_json::array({v.x(), v.y(), v.z()}); }

Expected<bool> CheckOptions(const ScrewPhantomOptions& o) {
  const auto finite_positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!std::isfinite(o.inclination_deg) || o.inclination_deg < 10 || o.inclination_deg > 80) {
    return OptionError("inclination_deg", "must be in [10, 80] degrees, got " + FormatShort(o.inclination_deg, 10));
  }
  if (!std::isfinite(o.deviation_deg) || std::abs(o.deviation_deg) > 80) {
    return OptionError("deviation_deg", "must be in [-80, 80] degrees, got " + FormatShort(o.deviation_deg, 10));
  }
  if (!finite_positive(o.voxel_mm))
    return OptionError("voxel_mm", "must be > 0 mm, got " + FormatShort(o.voxel_mm, 10));
  if (!std::isfinite(o.lattice_rotation_deg)) return OptionError("lattice_rotation_deg", "must be finite");
  if (!o.lattice_rotation_axis_W.allFinite() || !(o.lattice_rotation_axis_W.norm() > 0)) {
    return OptionError("lattice_rotation_axis_W", "must be a non-zero direction");
  }
  if (!o.axis_point_W_mm.allFinite()) return OptionError("axis_point_W_mm", "must be finite");
  if (!std::isfinite(o.gap_vox) || o.gap_vox < 0 || o.gap_vox > 4) {
    return OptionError("gap_vox", "must be in [0, 4] voxels, got " + FormatShort(o.gap_vox, 10));
  }
  if (!finite_positive(o.wall_mm)) return OptionError("wall_mm", "must be > 0 mm, got " + FormatShort(o.wall_mm, 10));
  double feature = o.wall_mm;
  if (o.kind == ScrewKind::kBarrel) {
    if (!finite_positive(o.barrel_length_mm)) return OptionError("barrel_length_mm", "must be > 0 mm");
    if (!finite_positive(o.barrel_end_radius_mm) || !std::isfinite(o.barrel_radius_mm) ||
        o.barrel_end_radius_mm > o.barrel_radius_mm) {
      return OptionError("barrel_end_radius_mm", "must be > 0 and ≤ barrel_radius_mm (" +
                                                     FormatShort(o.barrel_radius_mm, 10) + " mm), got " +
                                                     FormatShort(o.barrel_end_radius_mm, 10));
    }
    feature = std::min(feature, o.barrel_end_radius_mm);
  } else {
    if (!finite_positive(o.torus_tube_radius_mm)) return OptionError("torus_tube_radius_mm", "must be > 0 mm");
    if (!std::isfinite(o.torus_ring_radius_mm) ||
        !(o.torus_ring_radius_mm > o.torus_tube_radius_mm + o.wall_mm)) {
      return OptionError("torus_ring_radius_mm", "must be > torus_tube_radius_mm + wall_mm (" +
                                                     FormatShort(o.torus_tube_radius_mm + o.wall_mm, 10) +
                                                     " mm), got " + FormatShort(o.torus_ring_radius_mm, 10));
    }
    if (!std::isfinite(o.torus_arc_deg) || !(o.torus_arc_deg > 0) || !(o.torus_arc_deg < 180)) {
      return OptionError("torus_arc_deg", "must be in (0, 180) degrees, got " + FormatShort(o.torus_arc_deg, 10));
    }
    feature = std::min(feature, o.torus_tube_radius_mm);
  }
  if (o.voxel_mm > feature / 2) {
    return OptionError("voxel_mm", "must be at most half the smallest feature (" + FormatShort(feature, 10) +
                                       " mm), got " + FormatShort(o.voxel_mm, 10));
  }
  if (!std::isfinite(o.roll_from_deg) || !std::isfinite(o.roll_to_deg) || !std::isfinite(o.roll_by_deg) ||
      o.roll_by_deg == 0 || (o.roll_to_deg - o.roll_from_deg) * o.roll_by_deg < 0 ||
      std::abs((o.roll_to_deg - o.roll_from_deg) / o.roll_by_deg) > 1000) {
    return OptionError("roll_by_deg", "the roll sweep must step from roll_from_deg towards roll_to_deg "
                                      "in at most 1000 non-zero steps");
  }
  if (!finite_positive(o.v0_shell_fraction) || o.v0_shell_fraction > 1) {
    return OptionError("v0_shell_fraction", "must be in (0, 1], got " + FormatShort(o.v0_shell_fraction, 10));
  }
  return true;
}

// A value as the scene file has always carried it: "%.10g" read back. The phantom's scenes were first
// written with 10 significant digits, and the spec holds exactly those values, so that the printed
// file parses to the same doubles and every phantom result stays as it was. An angle goes in as the
// radians of its rounded degrees; the writer's degrees (15 significant digits) give back those 10.
// tests/sim/validation/screw_phantom_test.cc checks the equality against the former emitter.
double TenDigits(double v) { return std::strtod(FormatShort(v, 10).c_str(), nullptr); }

// DIR/scene.toml: the SceneSpec of the header's "The scene" paragraph, printed by the one scene
// writer (sim/scene/scene_file.h) with its keys chosen and each value's reason as a comment.
std::string SceneToml(const ScrewPhantom& p) {
  const ScrewPhantomOptions& o = p.options;
  const double h = o.voxel_mm, g = p.gap_mm;
  const double step_mm = -h / 4, accuracy_mm = h / 100, maximum_mm = 4 + 4 * g;
  const double angle_step_deg = h / 4 / p.moving_max_radius_mm / kDeg;

  SceneSpec spec;  // method: the default (robust); the validation overrides it per run
  spec.ApplyMethodDefaults();
  const auto body = [&](const char* name, bool fixed, int label) {
    BodySpec b;
    b.name = name;
    b.fixed = fixed;
    b.voxel_mm = TenDigits(h);
    b.source = LabelsSource{"labels.nii.gz", {label}};  // relative: the folder moves as a unit
    return b;  // origin: the centre of mass
  };
  spec.bodies = {body("block", true, 1), body(o.kind == ScrewKind::kBarrel ? "barrel" : "arc", false, 2)};
  spec.frame = FrameSpec{Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX()};
  spec.anatomy = AnatomicalFrame{Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX()};
  MotionSpec& m = spec.motion;
  m.step = Dof::kRoll;
  m.from = DofFromFileUnit(Dof::kRoll, TenDigits(o.roll_from_deg));
  m.to = DofFromFileUnit(Dof::kRoll, TenDigits(o.roll_to_deg));
  m.by = DofFromFileUnit(Dof::kRoll, TenDigits(o.roll_by_deg));
  m.criterion = Criterion::kHamilton;
  m.initial[static_cast<int>(Dof::kY)] = TenDigits(g);
  spec.contact_volume.v0_mm3 = TenDigits(p.v0_mm3);
  spec.contact_volume.step_mm = TenDigits(step_mm);
  spec.contact_volume.maximum_mm = TenDigits(maximum_mm);
  spec.contact_volume.accuracy_mm = TenDigits(accuracy_mm);
  for (const Dof dof : {Dof::kX, Dof::kZ}) spec.optimizer.gradient_step[dof] = TenDigits(h / 4);
  for (const Dof dof : {Dof::kPitch, Dof::kYaw})
    spec.optimizer.gradient_step[dof] = DofFromFileUnit(dof, TenDigits(angle_step_deg));
  spec.optimizer.capture_scale = 8.0;

  ScenePrintOptions print;
  const Eigen::Vector3d r = o.lattice_rotation_axis_W.normalized();
  print.header = {
      "Screw-joint phantom (jointsynth phantom-joint; sim/validation/screw_phantom.h): " +
          std::string(ScrewKindName(o.kind)) + ", inclination " + FormatShort(o.inclination_deg, 10) +
          " deg, deviation " + FormatShort(o.deviation_deg, 10) + " deg,",
      "h = " + FormatShort(h, 10) + " mm, lattice rotated " + FormatShort(o.lattice_rotation_deg, 10) + " deg about (" +
          FormatShort(r.x(), 4) + ", " + FormatShort(r.y(), 4) + ", " + FormatShort(r.z(), 4) + "), seed " +
          std::to_string(o.seed) + ".",
      "Rotation about the known axis is the true path; truth.json holds the axis and the true pose of",
      "every roll step (about the moving body's centre of mass, at its scanned seat, y as placed: a",
      "pressed path sits a roughly constant distance lower, which shifts the axis point, not its",
      "direction). No `method` key: the default method.",
  };
  print.keys = {"version", "body.name", "body.fixed", "body.voxel_mm", "body.labels", "body.origin", "frame",
                "anatomy", "motion.step", "motion.from", "motion.to", "motion.by", "motion.criterion",
                "motion.initial.vertical", "contact_volume.v0_mm3", "contact_volume.step_mm",
                "contact_volume.maximum_mm", "contact_volume.accuracy_mm", "optimizer.gradient_step",
                "optimizer.capture_scale"};
  std::map<std::string, std::string>& c = print.comments;
  c["body[0].labels"] = "relative to this file: the phantom's folder moves as a unit";
  c["frame"] = "The motion frame is the world frame; +y is vertical (superior).";
  c["anatomy"] = "The phantom's convention: a perfect path reports exactly A and B.";
  c["motion.initial"] = "the V0 search starts one gap (" + FormatShort(g, 4) +
                        " mm) above the seat, clear of contact; the free DOFs start at the scanned pose "
                        "(the first step's true pose is in truth.json)";
  c["contact_volume"] = "V0 = " + FormatShort(o.v0_shell_fraction, 10) +
                        " x the contact shell volume, the groove's surface (" + FormatShort(p.shell_area_mm2, 4) +
                        " mm2) times h:\nsmall, so that the pressed pose stays within a fraction of a voxel of the "
                        "true seat, yet\n" +
                        FormatShort(p.v0_mm3 / (h * h * h), 4) +
                        " voxel volumes, so that the contact is not a single voxel pair.";
  c["contact_volume.step_mm"] = "a quarter-voxel bracket step, so the regula falsi converges in a few steps";
  c["contact_volume.maximum_mm"] =
      "V0 is met within about two gaps of the start; the slack covers the optimiser's excursions";
  c["contact_volume.accuracy_mm"] = "y to 1/100 voxel";
  c["optimizer"] = "Central differences that move every voxel by at most a quarter voxel: h/4 for the\n"
                   "translations, h / (4 r_max) for the angles, r_max = " +
                   FormatShort(p.moving_max_radius_mm, 4) +
                   " mm being the moving body's farthest voxel\nfrom its origin. The robust measures are smooth "
                   "at that scale, and the true peak of f is only\nabout a voxel wide, so wider differences "
                   "straddle it.";
  c["optimizer.capture_scale"] = "the tracker's capture cross spans +-8 difference intervals (+-2 voxels at the far "
                                 "end) around its prediction; the polish stays within twice that";
  return PrintSceneToml(spec, print);
}

std::string TruthJson(const ScrewPhantom& p) {
  const ScrewPhantomOptions& o = p.options;
  nlohmann::ordered_json j;
  j["generator"] = "jointsynth phantom-joint (sim/screw_phantom.h)";
  j["version"] = JOINTSYNTH_VERSION;
  j["kind"] = ScrewKindName(o.kind);
  j["inclination_deg"] = o.inclination_deg;
  j["deviation_deg"] = o.deviation_deg;
  j["axis_direction_W"] = Vec(p.axis_direction_W);
  j["axis_point_W_mm"] = Vec(p.axis_point_W_mm);
  j["face_normal_W"] = Vec(p.face_normal_W);
  j["anatomy"] = {{"superior", {0, 1, 0}}, {"anterior", {0, 0, 1}}, {"medial", {1, 0, 0}}};
  j["voxel_mm"] = o.voxel_mm;
  j["gap_mm"] = p.gap_mm;
  j["lattice_rotation_deg"] = o.lattice_rotation_deg;
  j["lattice_rotation_axis_W"] = Vec(o.lattice_rotation_axis_W.normalized());
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(Vec(p.lattice_direction.row(r).transpose()));
  j["lattice_direction"] = rows;
  j["seed"] = o.seed;
  j["lattice_offset_W_mm"] = Vec(p.lattice_offset_W_mm);
  nlohmann::ordered_json dims;
  dims["wall_mm"] = o.wall_mm;
  if (o.kind == ScrewKind::kBarrel) {
    dims["barrel_radius_mm"] = o.barrel_radius_mm;
    dims["barrel_end_radius_mm"] = o.barrel_end_radius_mm;
    dims["barrel_length_mm"] = o.barrel_length_mm;
    dims["barrel_closed_upper_end"] = o.barrel_closed_upper_end;
  } else {
    dims["torus_ring_radius_mm"] = o.torus_ring_radius_mm;
    dims["torus_tube_radius_mm"] = o.torus_tube_radius_mm;
    dims["torus_arc_deg"] = o.torus_arc_deg;
    dims["groove_half_angle_deg"] = p.groove_half_angle_deg;
  }
  j["dimensions"] = dims;
  const ImageGeometry& geo = p.labels.geometry;
  j["labels"] = {{"file", "labels.nii.gz"},
                 {"static", 1},
                 {"moving", 2},
                 {"dims", {geo.dims.x(), geo.dims.y(), geo.dims.z()}},
                 {"static_voxels", p.static_voxels},
                 {"moving_voxels", p.moving_voxels}};
  j["origin_W_mm"] = Vec(p.origin_W_mm);
  j["moving_max_radius_mm"] = p.moving_max_radius_mm;
  j["shell_area_mm2"] = p.shell_area_mm2;
  j["v0_mm3"] = p.v0_mm3;
  j["pose_convention"] =
      "[x, y, z, roll, pitch, yaw] in mm and degrees, relative to the placement, motion frame = world, "
      "about origin_W_mm; R = R_y(roll) R_z(yaw) R_x(pitch); each pose is the rotation by axis_angle_deg "
      "about axis_direction_W through axis_point_W_mm";
  nlohmann::ordered_json steps = nlohmann::ordered_json::array();
  for (const ScrewTruthStep& s : p.truth) {
    nlohmann::ordered_json e;
    e["roll_deg"] = s.roll_deg;
    e["axis_angle_deg"] = s.axis_angle_rad / kDeg;
    e["pose"] = {s.pose[0], s.pose[1], s.pose[2], s.pose[3] / kDeg, s.pose[4] / kDeg, s.pose[5] / kDeg};
    steps.push_back(e);
  }
  j["steps"] = steps;
  return j.dump(2) + "\n";
}

}  // namespace

const char* ScrewKindName(ScrewKind kind) { return kind == ScrewKind::kBarrel ? "barrel" : "torus"; }

Eigen::Vector3d ScrewAxisDirection(double inclination_rad, double deviation_rad) {
  return Eigen::Vector3d(std::cos(inclination_rad) * std::sin(deviation_rad), std::sin(inclination_rad),
                         std::cos(inclination_rad) * std::cos(deviation_rad));
}

double AxisAngleForRoll(const Eigen::Vector3d& axis_direction_W, double roll_rad) {
  JOINTSYNTH_DEMAND(std::abs(axis_direction_W.norm() - 1) < 1e-9 && axis_direction_W.y() >= std::sin(5 * kDeg));
  const std::optional<double> theta = SolveAxisAngle(axis_direction_W, roll_rad);
  JOINTSYNTH_DEMAND(theta.has_value());
  return *theta;
}

PoseVector TruePoseForRoll(const Eigen::Vector3d& axis_direction_W, const Eigen::Vector3d& axis_point_W_mm,
                           const Eigen::Vector3d& origin_W_mm, double roll_rad) {
  const double theta = AxisAngleForRoll(axis_direction_W, roll_rad);
  PoseVector pose = WorldMotionToPose(RotationAboutLine(axis_direction_W, axis_point_W_mm, theta), origin_W_mm,
                                      Eigen::Matrix3d::Identity());
  return pose;
}

// The gap rule (header): clear the lift's brush with the groove by a quarter more than its bound.
// An Error when that gap leaves no moving body.
Expected<double> ScrewGap_mm(const ScrewPhantomOptions& options, double theta_max) {
  const double h = options.voxel_mm;
  const double tan_a = std::tan(options.inclination_deg * kDeg);
  double brush_mm = 0;
  if (options.kind == ScrewKind::kBarrel && options.barrel_closed_upper_end) {
    brush_mm = 0;  // the upper end wall blocks a vertical lift whatever the gap (header)
  } else if (options.kind == ScrewKind::kBarrel) {
    const double end_slope = 4 * (options.barrel_radius_mm - options.barrel_end_radius_mm) / options.barrel_length_mm;
    brush_mm = std::pow(end_slope * tan_a, 2) * options.barrel_end_radius_mm / 4;
  } else {
    const double phi_max = options.torus_arc_deg / 2 * kDeg + theta_max;
    const double delta = phi_max < M_PI / 2 ? std::atan(tan_a / std::cos(phi_max)) - options.inclination_deg * kDeg
                                            : M_PI / 2 - options.inclination_deg * kDeg;
    brush_mm = options.torus_tube_radius_mm * delta * delta / 4;
  }
  const double g = std::max(options.gap_vox * h, 0.25 * h + 1.25 * brush_mm);
  if (options.kind == ScrewKind::kBarrel) {
    const double k = (options.barrel_radius_mm - options.barrel_end_radius_mm) / std::pow(options.barrel_length_mm / 2, 2);
    const double end_slope = k * options.barrel_length_mm;
    if (!(options.barrel_length_mm / 2 > g) ||
        !(options.barrel_end_radius_mm - g * std::sqrt(1 + end_slope * end_slope) > h)) {
      return OptionError("gap_vox", "a gap of " + FormatShort(g, 10) + " mm leaves no moving barrel");
    }
  } else if (!(options.torus_tube_radius_mm - g > h)) {
    return OptionError("gap_vox", "a gap of " + FormatShort(g, 10) + " mm leaves no moving arc");
  }
  return g;
}

// The lattice p(m) = c + o + D·h·m around both solids, and the labels: 1 static, 2 moving (voxel
// centre inside the solid), the moving body's centre of mass and largest radius about it.
Expected<bool> LabelPhantom(const ScrewPhantomOptions& options, const Geometry& geo, ScrewPhantom& p) {
  const double h = options.voxel_mm;
  const Eigen::Vector3d& a = geo.a;
  const Eigen::Vector3d& n = geo.n;
  // The lattice: p(m) = c + o + D·h·m.
  const Eigen::Matrix3d D =
      Eigen::AngleAxisd(options.lattice_rotation_deg * kDeg, options.lattice_rotation_axis_W.normalized())
          .toRotationMatrix();
  Eigen::Vector3d xi = Eigen::Vector3d::Zero();
  if (options.seed != 0) {
    uint64_t state = options.seed;
    for (int i = 0; i < 3; ++i) xi[i] = static_cast<double>(NextSplitMix64(&state) >> 11) * 0x1.0p-53 - 0.5;
  }
  const Eigen::Vector3d o = D * (h * xi);
  p.lattice_direction = D;
  p.lattice_offset_W_mm = o;

  // Index box around both solids: the local bounding box's corners in lattice coordinates.
  Eigen::Vector3d llo, lhi;
  geo.LocalBounds(&llo, &lhi);
  Eigen::Matrix3d L_to_W;  // columns a, n, b
  L_to_W << a, n, geo.b;
  Eigen::Vector3d mlo = Eigen::Vector3d::Constant(1e300), mhi = Eigen::Vector3d::Constant(-1e300);
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d l((corner & 1) ? lhi.x() : llo.x(), (corner & 2) ? lhi.y() : llo.y(),
                            (corner & 4) ? lhi.z() : llo.z());
    const Eigen::Vector3d m = D.transpose() * (L_to_W * l - o) / h;
    mlo = mlo.cwiseMin(m);
    mhi = mhi.cwiseMax(m);
  }
  // The label map's size, checked before it is allocated (a tiny voxel_mm made std::bad_alloc).
  {
    const Eigen::Vector3d size_vox = mhi.array().ceil() - mlo.array().floor() + 5;
    if (std::string problem = GridSizeProblem(size_vox.x(), size_vox.y(), size_vox.z(), kMaxBodyVoxels);
        !problem.empty())
      return OptionError("voxel_mm", "a voxel of " + FormatShort(h, 10) + " mm makes " + problem);
  }
  const Eigen::Vector3i lo = (mlo.array().floor() - 2).cast<int>();
  const Eigen::Vector3i hi = (mhi.array().ceil() + 2).cast<int>();
  ImageGeometry& ig = p.labels.geometry;
  ig.dims = hi - lo + Eigen::Vector3i::Ones();
  ig.spacing_mm = Eigen::Vector3d::Constant(h);
  ig.direction = D;
  ig.origin_mm = geo.c + o + D * (h * lo.cast<double>());
  p.labels.data.assign(ig.size(), 0);

  // Voxelise: occupancy = voxel centre inside the solid. Centres are computed relative to c, from
  // the integer lattice coordinate m, so the truth does not depend on the index box.
  Eigen::Vector3d com_sum = Eigen::Vector3d::Zero();
  for (int kk = 0; kk < ig.dims.z(); ++kk)
    for (int jj = 0; jj < ig.dims.y(); ++jj)
      for (int ii = 0; ii < ig.dims.x(); ++ii) {
        const Eigen::Vector3d m = (lo + Eigen::Vector3i(ii, jj, kk)).cast<double>();
        const Eigen::Vector3d p_W = geo.c + o + D * (h * m);
        const Eigen::Vector3d l = geo.Local(p_W);
        const bool in_static = geo.InStatic(l), in_moving = geo.InMoving(l);
        JOINTSYNTH_DEMAND(!(in_static && in_moving));
        if (in_static) {
          p.labels.at(ii, jj, kk) = 1;
          ++p.static_voxels;
        } else if (in_moving) {
          p.labels.at(ii, jj, kk) = 2;
          ++p.moving_voxels;
          com_sum += ig.IndexToWorld_mm(Eigen::Vector3d(ii, jj, kk));
        }
      }
  if (p.static_voxels == 0 || p.moving_voxels == 0) {
    return OptionError("voxel_mm", "a voxel of " + FormatShort(h, 10) + " mm leaves a body without voxels");
  }
  p.origin_W_mm = com_sum / static_cast<double>(p.moving_voxels);
  for (int kk = 0; kk < ig.dims.z(); ++kk)
    for (int jj = 0; jj < ig.dims.y(); ++jj)
      for (int ii = 0; ii < ig.dims.x(); ++ii)
        if (p.labels.at(ii, jj, kk) == 2) {
          const double r = (ig.IndexToWorld_mm(Eigen::Vector3d(ii, jj, kk)) - p.origin_W_mm).norm();
          p.moving_max_radius_mm = std::max(p.moving_max_radius_mm, r);
        }
  return true;
}

Expected<ScrewPhantom> MakeScrewPhantom(const ScrewPhantomOptions& options) {
  if (Expected<bool> ok = CheckOptions(options); !ok.ok()) return ok.error();
  ScrewPhantom p;
  p.options = options;
  const double h = options.voxel_mm;

  // Axis and the local frame.
  const Eigen::Vector3d a = ScrewAxisDirection(options.inclination_deg * kDeg, options.deviation_deg * kDeg);
  const Eigen::Vector3d n = (Eigen::Vector3d::UnitY() - a.y() * a).normalized();
  p.axis_direction_W = a;
  p.axis_point_W_mm = options.axis_point_W_mm;
  p.face_normal_W = n;

  // The roll sweep's rotations about the axis (the same step values as the simulation's).
  MotionSpec motion;
  motion.step = Dof::kRoll;
  motion.from = DofFromFileUnit(Dof::kRoll, options.roll_from_deg);
  motion.to = DofFromFileUnit(Dof::kRoll, options.roll_to_deg);
  motion.by = DofFromFileUnit(Dof::kRoll, options.roll_by_deg);
  const std::vector<double> rolls = StepValues(motion);
  std::vector<double> thetas;
  double theta_max = 0;
  for (double roll : rolls) {
    const std::optional<double> theta = SolveAxisAngle(a, roll);
    if (!theta) {
      return OptionError("roll_from_deg", "no rotation about the axis has roll " + FormatShort(roll / kDeg, 10) +
                                              " degrees (inclination " + FormatShort(options.inclination_deg, 10) +
                                              ")");
    }
    thetas.push_back(*theta);
    theta_max = std::max(theta_max, std::abs(*theta));
  }

  const double tan_a = std::tan(options.inclination_deg * kDeg);
  const Expected<double> gap = ScrewGap_mm(options, theta_max);
  if (!gap) return gap.error();
  p.gap_mm = *gap;
  const double g = p.gap_mm;

  Geometry geo;
  geo.kind = options.kind;
  geo.c = options.axis_point_W_mm;
  geo.a = a;
  geo.n = n;
  geo.b = a.cross(n);
  geo.g = g;
  geo.w = options.wall_mm;
  geo.rho0 = options.barrel_radius_mm;
  geo.half_length = options.barrel_length_mm / 2;
  geo.closed_upper = options.barrel_closed_upper_end;
  geo.k = (options.barrel_radius_mm - options.barrel_end_radius_mm) / (geo.half_length * geo.half_length);
  geo.ring = options.torus_ring_radius_mm;
  geo.tube = options.torus_tube_radius_mm;
  geo.arc_half_rad = options.torus_arc_deg / 2 * kDeg;
  geo.groove_half_rad = geo.arc_half_rad + theta_max + 10 * kDeg;
  geo.cone_slope = tan_a;
  if (options.kind == ScrewKind::kTorus) {
    p.groove_half_angle_deg = geo.groove_half_rad / kDeg;
    if (p.groove_half_angle_deg > kMaxGrooveHalfAngleDeg) {
      return OptionError("torus_arc_deg", "the groove would span " + FormatShort(2 * p.groove_half_angle_deg, 10) +
                                              " degrees about the axis (the arc plus the roll sweep's " +
                                              FormatShort(2 * theta_max / kDeg, 10) + " degrees); at most " +
                                              FormatShort(2 * kMaxGrooveHalfAngleDeg, 10));
    }
  }

  if (Expected<bool> ok = LabelPhantom(options, geo, p); !ok.ok()) return ok.error();

  // Truth: the rotation about the axis of every roll step, as a pose about the centre of mass.
  for (size_t i = 0; i < rolls.size(); ++i) {
    ScrewTruthStep step;
    step.roll_deg = options.roll_from_deg + static_cast<double>(i) * options.roll_by_deg;
    step.axis_angle_rad = thetas[i];
    step.pose = WorldMotionToPose(RotationAboutLine(a, geo.c, thetas[i]), p.origin_W_mm,
                                  Eigen::Matrix3d::Identity());
    p.truth.push_back(step);
  }

  p.shell_area_mm2 = ShellArea_mm2(geo);
  p.v0_mm3 = options.v0_shell_fraction * p.shell_area_mm2 * h;
  p.scene_toml = SceneToml(p);
  p.truth_json = TruthJson(p);
  return p;
}

Expected<bool> WriteScrewPhantom(const ScrewPhantom& phantom, const std::filesystem::path& dir, bool force) {
  const std::filesystem::path labels = dir / "labels.nii.gz", scene = dir / "scene.toml",
                              truth = dir / "truth.json";
  std::error_code ec;
  if (!force) {
    for (const auto& path : {labels, scene, truth}) {
      if (std::filesystem::exists(path, ec)) {
        return Error{path.string(), 0, "", "exists; pass --force to replace it"};
      }
    }
  }
  if (Expected<bool> made = MakeOutputFolder(dir); !made.ok()) return made.error();
  // The scene last: a scene.toml never names a label map that is not there yet.
  if (Expected<bool> w = WriteLabelImage(phantom.labels, labels.string()); !w.ok()) return w.error();
  if (Expected<bool> w = WriteFileAtomic(truth, phantom.truth_json); !w.ok()) return w.error();
  if (Expected<bool> w = WriteFileAtomic(scene, phantom.scene_toml); !w.ok()) return w.error();
  return true;
}

}  // namespace jointsynth
