// Tests sim/validation/screw_phantom.h: the phantom's truth (the true roll sweep fitted by FitAxis gives the
// axis and A, B; each true pose has the stepped roll and fixes the axis), the written scene (it loads,
// two disjoint bodies, a groove that is the documented surface of revolution), lattice rotation and
// seeds (voxels change, truth does not), bad options, and that the scene text, now printed by the one
// scene writer (PrintSceneToml), parses to bitwise the same scene as the former hand-written emitter's.
// The geometry is re-derived here from the header's formulas, independently of the generator's code.
#include "sim/validation/screw_phantom.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sim/search/axis_fit.h"
#include "sim/scene/pose.h"
#include "sim/scene/scene.h"
#include "sim/scene/scene_file.h"

namespace jointsynth {
namespace {

constexpr double kDeg = M_PI / 180.0;

// a(A, B) = (cos A sin B, sin A, cos A cos B): the convention, written out again.
Eigen::Vector3d Axis(double A_deg, double B_deg) {
  const double A = A_deg * kDeg, B = B_deg * kDeg;
  return Eigen::Vector3d(std::cos(A) * std::sin(B), std::sin(A), std::cos(A) * std::cos(B));
}

double LineAngleDeg(const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
  return std::atan2(x.cross(y).norm(), std::abs(x.dot(y))) / kDeg;
}

AnatomicalFrame PhantomAnatomy() {
  AnatomicalFrame f;
  f.superior_W = Eigen::Vector3d::UnitY();
  f.anterior_W = Eigen::Vector3d::UnitZ();
  f.medial_W = Eigen::Vector3d::UnitX();
  return f;
}

// The joint's local coordinates (s, u, v) of the header: along a, along n (⟂ a, most upward), along
// b = a × n.
struct LocalFrame {
  Eigen::Vector3d c, a, n, b;
  LocalFrame(const Eigen::Vector3d& c_in, double A_deg, double B_deg) : c(c_in), a(Axis(A_deg, B_deg)) {
    n = (Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitY().dot(a) * a).normalized();
    b = a.cross(n);
  }
  Eigen::Vector3d Local(const Eigen::Vector3d& p) const {
    return Eigen::Vector3d((p - c).dot(a), (p - c).dot(n), (p - c).dot(b));
  }
};

std::filesystem::path TempDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("jointsynth_screw_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

std::vector<Eigen::Vector3d> OccupiedCentres_W(const VoxelGrid& grid) {
  std::vector<Eigen::Vector3d> out;
  for (int k = 0; k < grid.dims().z(); ++k)
    for (int j = 0; j < grid.dims().y(); ++j)
      for (int i = 0; i < grid.dims().x(); ++i)
        if (grid.occupied(i, j, k)) out.push_back(grid.VoxelCentre_W_mm(Eigen::Vector3i(i, j, k)));
  return out;
}

ScrewPhantom Make(const ScrewPhantomOptions& options) {
  Expected<ScrewPhantom> p = MakeScrewPhantom(options);
  EXPECT_TRUE(p.ok()) << (p.ok() ? "" : p.error().ToString());
  return std::move(p).value();
}

// ---------------------------------------------------------------------------------------------------
// The reference: the phantom's hand-written scene emitter as it was before the scene went through
// PrintSceneToml, copied verbatim. The phantom results recorded so far ran these scenes, so
// the new text must parse to bitwise the same values.

std::string ReferenceShort(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", v);
  return buffer;
}

std::string ReferenceNum(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", v);
  std::string s = buffer;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string ReferenceSceneToml(const ScrewPhantom& p) {
  const auto Num = ReferenceNum;
  const auto Short = ReferenceShort;
  const ScrewPhantomOptions& o = p.options;
  const double h = o.voxel_mm, g = p.gap_mm;
  const double step_mm = -h / 4, accuracy_mm = h / 100, maximum_mm = 4 + 4 * g;
  const double angle_step_deg = h / 4 / p.moving_max_radius_mm / kDeg;
  std::ostringstream t;
  t << "# Screw-joint phantom (jointsynth phantom-joint; sim/screw_phantom.h): " << ScrewKindName(o.kind)
    << ", inclination " << Num(o.inclination_deg) << " deg, deviation " << Num(o.deviation_deg)
    << " deg,\n# h = " << Num(h) << " mm, lattice rotated " << Num(o.lattice_rotation_deg)
    << " deg about (" << Short(o.lattice_rotation_axis_W.normalized().x()) << ", "
    << Short(o.lattice_rotation_axis_W.normalized().y()) << ", " << Short(o.lattice_rotation_axis_W.normalized().z())
    << "), seed " << o.seed << ".\n"
    << "# Rotation about the known axis is the true path; truth.json holds the axis and the true pose of\n"
    << "# every roll step (about the moving body's centre of mass, at its scanned seat, y as placed: a\n"
    << "# pressed path sits a roughly constant distance lower, which shifts the axis point, not its\n"
    << "# direction). No `method` key: the default method.\n"
    << "version = 1\n\n"
    << "[[body]]\nname = \"block\"\nfixed = true\nvoxel_mm = " << Num(h) << "\n"
    << "labels = { file = \"labels.nii.gz\", label = 1 }\n\n"
    << "[[body]]\nname = \"" << (o.kind == ScrewKind::kBarrel ? "barrel" : "arc") << "\"\nvoxel_mm = " << Num(h)
    << "\nlabels = { file = \"labels.nii.gz\", label = 2 }\norigin = \"centre_of_mass\"\n\n"
    << "[frame]                        # the motion frame is the world frame; +y is vertical (superior)\n"
    << "vertical = [0.0, 1.0, 0.0]\nhorizontal = [1.0, 0.0, 0.0]\n\n"
    << "[anatomy]                      # the phantom's convention: a perfect path reports exactly A and B\n"
    << "superior = [0.0, 1.0, 0.0]\nanterior = [0.0, 0.0, 1.0]\nmedial = [1.0, 0.0, 0.0]\n\n"
    << "[motion]\nstep = \"roll\"\nfrom = " << Num(o.roll_from_deg) << "\nto = " << Num(o.roll_to_deg)
    << "\nby = " << Num(o.roll_by_deg) << "\ncriterion = \"hamilton\"\n"
    << "# The V0 search starts one gap (" << Short(g) << " mm) above the seat, clear of contact; the free DOFs\n"
    << "# start at the scanned pose (the first step's true pose is in truth.json).\n"
    << "initial = { vertical = " << Num(g) << " }\n\n"
    << "[contact_volume]\n"
    << "# V0 = " << Num(o.v0_shell_fraction) << " x the contact shell volume, the groove's surface ("
    << Short(p.shell_area_mm2) << " mm2) times h:\n"
    << "# small, so that the pressed pose stays within a fraction of a voxel of the true seat, yet\n"
    << "# " << Short(p.v0_mm3 / (h * h * h)) << " voxel volumes, so that the contact is not a single voxel pair.\n"
    << "v0_mm3 = " << Num(p.v0_mm3) << "\n"
    << "# A quarter-voxel bracket step, so the regula falsi converges in a few steps; y to 1/100 voxel.\n"
    << "step_mm = " << Num(step_mm) << "\n"
    << "# V0 is met within about two gaps of the start; the slack covers the optimiser's excursions.\n"
    << "maximum_mm = " << Num(maximum_mm) << "\naccuracy_mm = " << Num(accuracy_mm) << "\n\n"
    << "[optimizer]\n"
    << "# Central differences that move every voxel by at most a quarter voxel: h/4 for the\n"
    << "# translations, h / (4 r_max) for the angles, r_max = " << Short(p.moving_max_radius_mm)
    << " mm being the moving body's farthest voxel\n# from its origin. The robust measures are smooth "
       "at that scale, and the true peak of f is only\n# about a voxel wide, so wider differences straddle it.\n"
    << "gradient_step = { horizontal = " << Num(h / 4) << ", depth = " << Num(h / 4) << ", pitch = " << Num(angle_step_deg)
    << ", yaw = " << Num(angle_step_deg) << " }\n"
    << "# The tracker's capture cross spans +-8 difference intervals (+-2 voxels at the far end) around\n"
    << "# its prediction; the polish stays within twice that.\n"
    << "capture_scale = 8.0\n";
  return t.str();
}

// The scene text through PrintSceneToml parses to exactly the reference emitter's scene: the full
// print (every key at full precision) of both parses is the same text, so every value is bitwise the
// same, and so is the step's printed precision (value_decimals, which the full print leaves out).
TEST(ScrewPhantomSceneFile, ParsesToTheReferenceEmittersScene) {
  struct Case {
    ScrewKind kind;
    double inclination_deg, deviation_deg, voxel_mm, lattice_rotation_deg;
    uint64_t seed;
    double roll_by_deg;
  };
  const Case cases[] = {
      {ScrewKind::kBarrel, 42, 16, 0.5, 0, 0, 2.5},  {ScrewKind::kBarrel, 25, 5, 0.5, 0, 0, 2.5},
      {ScrewKind::kBarrel, 60, 30, 0.7, 23, 9, 2.5}, {ScrewKind::kBarrel, 37.3, -12.7, 0.7, 0, 3, 1.7},
      {ScrewKind::kTorus, 42, 16, 0.5, 0, 0, 2.5},   {ScrewKind::kTorus, 30, 25, 0.7, 0, 0, 2.5},
      {ScrewKind::kTorus, 55, 10, 0.5, 23, 5, 2.5},  {ScrewKind::kTorus, 48.5, -20, 0.7, 17, 0, 1.25},
  };
  const std::filesystem::path file = "/phantoms/case/scene.toml";
  for (const Case& k : cases) {
    ScrewPhantomOptions o;
    o.kind = k.kind;
    o.inclination_deg = k.inclination_deg;
    o.deviation_deg = k.deviation_deg;
    o.voxel_mm = k.voxel_mm;
    o.lattice_rotation_deg = k.lattice_rotation_deg;
    o.seed = k.seed;
    o.roll_by_deg = k.roll_by_deg;
    o.axis_point_W_mm = Eigen::Vector3d(1.5, -2.0, 3.25);
    SCOPED_TRACE(std::string(ScrewKindName(k.kind)) + " A" + std::to_string(k.inclination_deg) + " B" +
                 std::to_string(k.deviation_deg) + " h" + std::to_string(k.voxel_mm));
    const ScrewPhantom p = Make(o);
    const Expected<SceneSpec> reference = ParseSceneString(ReferenceSceneToml(p), file);
    ASSERT_TRUE(reference.ok()) << reference.error().ToString();
    const Expected<SceneSpec> scene = ParseSceneString(p.scene_toml, file);
    ASSERT_TRUE(scene.ok()) << scene.error().ToString() << "\n" << p.scene_toml;
    EXPECT_EQ(PrintSceneToml(*scene), PrintSceneToml(*reference)) << p.scene_toml;
    EXPECT_EQ(scene->motion.value_decimals, reference->motion.value_decimals);
    EXPECT_EQ(scene->method, Method::kRobust);

    // The label map is named relatively, so the folder can be moved as a unit.
    for (const BodySpec& body : scene->bodies)
      EXPECT_EQ(std::get<LabelsSource>(body.source).file, std::filesystem::path("/phantoms/case/labels.nii.gz"));
    size_t relative = 0;
    for (size_t at = 0; (at = p.scene_toml.find("file = \"labels.nii.gz\"", at)) != std::string::npos; ++at) ++relative;
    EXPECT_EQ(relative, 2u) << p.scene_toml;
    // No `method` key (the validation picks the method per run): no line starts with it.
    EXPECT_NE(p.scene_toml.rfind("method", 0), 0u);
    EXPECT_EQ(p.scene_toml.find("\nmethod"), std::string::npos) << p.scene_toml;
  }
}

TEST(ScrewPhantomTruth, TrueRollSweepFitsTheAxis) {
  // Exact poses: FitAxis must return the axis essentially to round-off; 0.01° is the bound.
  const double cases[][2] = {{25, 0}, {42, 16}, {60, -20}, {35, 40}, {10, 0}, {75, 60}};
  for (ScrewKind kind : {ScrewKind::kBarrel, ScrewKind::kTorus}) {
    for (const auto& ab : cases) {
      ScrewPhantomOptions o;
      o.kind = kind;
      o.inclination_deg = ab[0];
      o.deviation_deg = ab[1];
      o.voxel_mm = 1.0;  // the truth does not depend on h; coarse is fast
      o.axis_point_W_mm = Eigen::Vector3d(3.0, -7.0, 11.0);
      const ScrewPhantom p = Make(o);
      SCOPED_TRACE(std::string(ScrewKindName(kind)) + " A=" + std::to_string(ab[0]) + " B=" + std::to_string(ab[1]));
      ASSERT_EQ(p.truth.size(), 9u);  // −10 … 10 by 2.5
      std::vector<Eigen::Isometry3d> motions;
      for (size_t i = 0; i < p.truth.size(); ++i) {
        const double roll_rad = (-10.0 + 2.5 * i) * kDeg;
        EXPECT_NEAR(p.truth[i].roll_deg, -10.0 + 2.5 * i, 1e-12);
        const PoseVector pose = TruePoseForRoll(Axis(ab[0], ab[1]), o.axis_point_W_mm, p.origin_W_mm, roll_rad);
        EXPECT_LT((pose - p.truth[i].pose).cwiseAbs().maxCoeff(), 1e-12);
        motions.push_back(PoseToWorldMotion(pose, p.origin_W_mm, Eigen::Matrix3d::Identity()));
      }
      const AxisFit fit = FitAxis(motions, p.origin_W_mm, PhantomAnatomy());
      ASSERT_TRUE(fit.valid);
      EXPECT_LT(LineAngleDeg(fit.direction_W, Axis(ab[0], ab[1])), 0.01);
      EXPECT_NEAR(fit.inclination_deg, ab[0], 0.01);
      EXPECT_NEAR(fit.deviation_deg, ab[1], 0.01);
      // The fitted point lies on the true axis.
      EXPECT_LT((fit.point_W_mm - o.axis_point_W_mm).cross(Axis(ab[0], ab[1])).norm(), 1e-6);
      EXPECT_LT(fit.dispersion_deg, 0.01);
      // And the generator's own stored direction is the convention's.
      EXPECT_LT((p.axis_direction_W - Axis(ab[0], ab[1])).norm(), 1e-15);
    }
  }
}

TEST(ScrewPhantomTruth, TruePoseHasTheRollAndFixesTheAxis) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> inc(25, 80), dev(-45, 45), pos(-30, 30);
  for (int trial = 0; trial < 40; ++trial) {
    const double A_deg = inc(rng);
    const Eigen::Vector3d a = Axis(A_deg, dev(rng));
    const Eigen::Vector3d c(pos(rng), pos(rng), pos(rng)), origin(pos(rng), pos(rng), pos(rng));
    for (double roll_deg : {-30.0, -10.0, -2.5, 0.0, 1e-4, 3.0, 10.0, 30.0}) {
      if (std::abs(roll_deg) > 10 && A_deg < 50) continue;  // a shallow axis cannot roll that far
      const double roll = roll_deg * kDeg;
      const PoseVector pose = TruePoseForRoll(a, c, origin, roll);
      EXPECT_NEAR(pose[3], roll, 1e-12);
      const Eigen::Isometry3d M = PoseToWorldMotion(pose, origin, Eigen::Matrix3d::Identity());
      // The pose's rotation really is R_y(roll)·R_z(yaw)·R_x(pitch) of the motion.
      EXPECT_LT((PoseRotation(pose[3], pose[4], pose[5]) - M.linear()).cwiseAbs().maxCoeff(), 1e-12);
      // Every point of the axis is fixed: a rotation about the axis, with no slide along it.
      for (double t : {-20.0, 0.0, 15.0}) EXPECT_LT((M * (c + t * a) - (c + t * a)).norm(), 1e-9);
      // θ·a_y ≈ roll to first order (d roll/dθ = a_y at 0; the second-order term is below 1e-10 here).
      const double theta = AxisAngleForRoll(a, roll);
      if (std::abs(roll_deg) <= 1e-4) {
        EXPECT_NEAR(theta * a.y(), roll, 1e-10);
      }
      // The rotation angle of M is |θ| (about ±a).
      EXPECT_NEAR(Eigen::AngleAxisd(M.linear()).angle(), std::abs(theta), 1e-9);
    }
  }
}

// Loads the written scene and checks the bodies against the header's analytic solids.
struct SceneCase {
  ScrewKind kind;
  double lattice_rotation_deg;
  uint64_t seed;
};
void PrintTo(const SceneCase& c, std::ostream* os) {
  *os << ScrewKindName(c.kind) << ", lattice rotation " << c.lattice_rotation_deg << " deg, seed " << c.seed;
}
class ScrewPhantomScene : public ::testing::TestWithParam<SceneCase> {};

TEST_P(ScrewPhantomScene, LoadsAsTwoDisjointBodiesWithTheAnalyticGroove) {
  ScrewPhantomOptions o;
  o.kind = GetParam().kind;
  o.inclination_deg = 42;
  o.deviation_deg = 16;
  o.voxel_mm = 0.5;
  o.lattice_rotation_deg = GetParam().lattice_rotation_deg;
  o.seed = GetParam().seed;
  o.axis_point_W_mm = Eigen::Vector3d(4.0, 2.0, -6.0);
  const ScrewPhantom p = Make(o);
  const std::filesystem::path dir = TempDir(std::string(ScrewKindName(o.kind)) + std::to_string(o.seed));
  ASSERT_TRUE(WriteScrewPhantom(p, dir, false).ok());
  // No `method` key: the validation picks the method; the scene uses the default.
  EXPECT_EQ(p.scene_toml.find("\nmethod"), std::string::npos);

  Expected<Scene> scene = LoadScene(dir / "scene.toml");
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  const SceneSpec& spec = scene->spec;
  EXPECT_EQ(spec.method, Method::kRobust);
  EXPECT_EQ(spec.motion.step, Dof::kRoll);
  EXPECT_NEAR(spec.motion.from, -10 * kDeg, 1e-15);
  EXPECT_NEAR(spec.motion.to, 10 * kDeg, 1e-15);
  EXPECT_NEAR(spec.motion.by, 2.5 * kDeg, 1e-15);
  EXPECT_EQ(spec.anatomy.medial_W, Eigen::Vector3d::UnitX());
  EXPECT_EQ(spec.R_WN(), Eigen::Matrix3d::Identity());
  EXPECT_NEAR(spec.contact_volume.v0_mm3, p.v0_mm3, 1e-6 * p.v0_mm3);
  EXPECT_GT(spec.contact_volume.v0_mm3, 0);
  EXPECT_NEAR(spec.ResolvedStep_mm(), -0.125, 1e-12);

  const VoxelGrid& fixed = scene->fixed.grid();
  const VoxelGrid& moving = scene->moving.grid();
  EXPECT_EQ(fixed.CountOccupied(), p.static_voxels);
  EXPECT_EQ(moving.CountOccupied(), p.moving_voxels);
  // The centre of mass agrees with the truth's origin (to the NIfTI header's float precision).
  EXPECT_LT((scene->origin_W_mm - p.origin_W_mm).norm(), 1e-4);

  // Disjoint voxel sets: every moving centre lands on a fixed-lattice point that is empty.
  const std::vector<Eigen::Vector3d> moving_W = OccupiedCentres_W(moving);
  const std::vector<Eigen::Vector3d> fixed_W = OccupiedCentres_W(fixed);
  const Eigen::Isometry3d X_GW = fixed.X_WG().inverse();
  int overlapping = 0;
  for (const Eigen::Vector3d& q : moving_W) {
    const Eigen::Vector3d g = X_GW * q / fixed.voxel_mm();
    const Eigen::Vector3d r = g.array().round();
    ASSERT_LT((g - r).cwiseAbs().maxCoeff(), 1e-3);  // one lattice
    if (fixed.occupied(r.cast<int>())) ++overlapping;
  }
  EXPECT_EQ(overlapping, 0);

  const LocalFrame f(o.axis_point_W_mm, 42, 16);
  const double h = o.voxel_mm, g = p.gap_mm, w = o.wall_mm, tol = 1e-4;  // tol: header floats
  EXPECT_GE(g, 0.5 * h - 1e-12);  // the least gap (gap_vox = 0.5): the solids never touch
  const double sqrt3h = std::sqrt(3.0) * h;
  if (o.kind == ScrewKind::kBarrel) {
    const double half = o.barrel_length_mm / 2;
    const double k = (o.barrel_radius_mm - o.barrel_end_radius_mm) / (half * half);
    const auto rho = [&](double s) { return o.barrel_radius_mm - k * s * s; };
    const auto rho_moving = [&](double s) { return rho(s) - g * std::sqrt(1 + 4 * k * k * s * s); };
    // Static: inside the block, never inside the groove (below the face, within ρ(s) of the axis).
    for (const Eigen::Vector3d& q : fixed_W) {
      const Eigen::Vector3d l = f.Local(q);
      const double r = std::hypot(l.y(), l.z());
      EXPECT_LE(l.y(), tol);
      EXPECT_GE(l.x(), -(half + w) - tol);  // the lower end wall
      EXPECT_LE(l.x(), half + tol);         // open at the upper end
      EXPECT_FALSE(std::abs(l.x()) < half - tol && r < rho(l.x()) - tol) << "static voxel in the groove";
    }
    // The block minus the half barrel: its volume, to the voxelisation's surface error.
    double half_barrel_mm3 = 0;
    for (int i = 0; i < 4000; ++i) {
      const double s = -half + (i + 0.5) * (2 * half / 4000);
      half_barrel_mm3 += 0.5 * M_PI * rho(s) * rho(s) * (2 * half / 4000);
    }
    const double block_mm3 = (2 * half + w) * (o.barrel_radius_mm + w) * (2 * o.barrel_radius_mm + 2 * w);
    EXPECT_NEAR(fixed.CountOccupied() * h * h * h, block_mm3 - half_barrel_mm3, 0.03 * block_mm3);
    // Moving: inside the moving profile; and in every slice of one voxel along the axis its farthest
    // voxel from the axis reaches the profile to within half a voxel (the surface is really there: a
    // slice holds lattice points at every angle about the axis, so one lies that close below it).
    std::vector<double> max_r(64, 0);
    const double slice = h;
    for (const Eigen::Vector3d& q : moving_W) {
      const Eigen::Vector3d l = f.Local(q);
      const double r = std::hypot(l.y(), l.z());
      EXPECT_LE(std::abs(l.x()), half - g + tol);
      EXPECT_LE(r, rho_moving(l.x()) + tol);
      const int bin = static_cast<int>(std::floor((l.x() + half) / slice));
      ASSERT_GE(bin, 0);
      ASSERT_LT(bin, 64);
      max_r[bin] = std::max(max_r[bin], r);
    }
    for (int bin = 1; (bin + 2) * slice < 2 * (half - g); ++bin) {
      const double s0 = -half + bin * slice, s1 = s0 + slice;
      EXPECT_GE(max_r[bin], std::min(rho_moving(s0), rho_moving(s1)) - 0.5 * h) << "slice " << bin;
    }
    // A solid of revolution: the moving voxels split evenly among 12 sectors about the axis.
    std::vector<int> sector(12, 0);
    for (const Eigen::Vector3d& q : moving_W) {
      const Eigen::Vector3d l = f.Local(q);
      if (std::hypot(l.y(), l.z()) < 1.0) continue;
      const double phi = std::atan2(l.z(), -l.y()) + M_PI;
      ++sector[std::min(11, static_cast<int>(phi / (2 * M_PI) * 12))];
    }
    const double mean = std::accumulate(sector.begin(), sector.end(), 0.0) / 12;
    for (int count : sector) EXPECT_NEAR(count, mean, 0.05 * mean);
  } else {
    const double R = o.torus_ring_radius_mm, rt = o.torus_tube_radius_mm, half_arc = o.torus_arc_deg / 2;
    for (const Eigen::Vector3d& q : fixed_W) {
      const Eigen::Vector3d l = f.Local(q);
      const double r = std::hypot(l.y(), l.z());
      // A trough: the shell r_t < d_ring ≤ r_t + w below the cone r = R_t + s·tan A, |φ| ≤ Φ_g.
      const double d_ring = std::hypot(r - R, l.x());
      EXPECT_GT(d_ring, rt - tol) << "static voxel in the tube";
      EXPECT_LE(d_ring, rt + w + tol);
      EXPECT_GE(r, R + l.x() * std::tan(42 * kDeg) - tol);
      EXPECT_LE(std::abs(std::atan2(l.z(), -l.y())) / kDeg, p.groove_half_angle_deg + 1e-3);
    }
    // Moving: an arc of the tube of radius r_t − g, |φ| ≤ Φ_m; in every 5° of arc and every 45° of the
    // tube's cross-section (a patch of about 3 mm², holding lattice points at many depths) its
    // farthest voxel from the ring reaches r_t − g to within half a voxel.
    const int arc_bins = static_cast<int>(o.torus_arc_deg / 5);
    std::vector<double> reach(arc_bins * 8, 0);
    for (const Eigen::Vector3d& q : moving_W) {
      const Eigen::Vector3d l = f.Local(q);
      const double r = std::hypot(l.y(), l.z());
      const double d_ring = std::hypot(r - R, l.x());
      const double phi_deg = std::atan2(l.z(), -l.y()) / kDeg;
      EXPECT_LE(d_ring, rt - g + tol);
      EXPECT_LE(std::abs(phi_deg), half_arc + tol);
      const int arc_bin = static_cast<int>(std::floor((phi_deg + half_arc) / 5));
      const double psi = std::atan2(l.x(), r - R) + M_PI;
      const int psi_bin = std::min(7, static_cast<int>(psi / (2 * M_PI) * 8));
      if (arc_bin >= 0 && arc_bin < arc_bins) reach[arc_bin * 8 + psi_bin] = std::max(reach[arc_bin * 8 + psi_bin], d_ring);
    }
    for (int arc_bin = 0; arc_bin < arc_bins; ++arc_bin)
      for (int psi_bin = 0; psi_bin < 8; ++psi_bin)
        EXPECT_GE(reach[arc_bin * 8 + psi_bin], rt - g - 0.5 * h) << arc_bin << " " << psi_bin;
  }

  // The groove hugs the moving body: most moving voxels on its lower surface (1 mm below the face or
  // the cone, away from the arc's free ends) have a static voxel within g + 2√3 voxels.
  int lower_surface = 0, hugged = 0;
  const double reach_mm = g + 2 * sqrt3h;
  for (const Eigen::Vector3d& q : moving_W) {
    const Eigen::Vector3d l = f.Local(q);
    const bool lower = o.kind == ScrewKind::kBarrel
                           ? l.y() <= -1.5
                           : (std::hypot(l.y(), l.z()) - o.torus_ring_radius_mm) * std::cos(42 * kDeg) -
                                         l.x() * std::sin(42 * kDeg) >= 1.0 &&
                                 std::abs(std::atan2(l.z(), -l.y())) / kDeg <= o.torus_arc_deg / 2 - 3;
    if (!lower) continue;
    const Eigen::Vector3d gm = moving.X_WG().inverse() * q / h;
    const Eigen::Vector3i ijk = gm.array().round().cast<int>();
    bool surface = false;
    for (int d = 0; d < 3; ++d)
      for (int sgn : {-1, 1}) surface |= !moving.occupied(ijk + sgn * Eigen::Vector3i::Unit(d));
    if (!surface) continue;
    ++lower_surface;
    for (const Eigen::Vector3d& s : fixed_W)
      if ((s - q).norm() <= reach_mm) {
        ++hugged;
        break;
      }
  }
  ASSERT_GT(lower_surface, 50);
  EXPECT_GE(hugged, 0.9 * lower_surface);

  // truth.json: the axis, the angles, and one pose per step.
  std::ifstream in(dir / "truth.json");
  const nlohmann::json truth = nlohmann::json::parse(in);
  EXPECT_EQ(truth["kind"], ScrewKindName(o.kind));
  EXPECT_EQ(truth["inclination_deg"].get<double>(), 42);
  ASSERT_EQ(truth["steps"].size(), 9u);
  for (int i = 0; i < 9; ++i) {
    EXPECT_NEAR(truth["steps"][i]["pose"][3].get<double>(), -10 + 2.5 * i, 1e-9);
    for (int d = 0; d < 3; ++d)
      EXPECT_NEAR(truth["steps"][i]["pose"][d].get<double>(), p.truth[i].pose[d], 1e-12);
  }
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(truth["axis_direction_W"][d].get<double>(), Axis(42, 16)[d], 1e-15);

  // Not overwritten without force; overwritten with it.
  const Expected<bool> again = WriteScrewPhantom(p, dir, false);
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.error().ToString().find("--force"), std::string::npos);
  EXPECT_TRUE(WriteScrewPhantom(p, dir, true).ok());
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Kinds, ScrewPhantomScene,
                         ::testing::Values(SceneCase{ScrewKind::kBarrel, 0, 5}, SceneCase{ScrewKind::kTorus, 0, 5},
                                           SceneCase{ScrewKind::kBarrel, 23, 9}, SceneCase{ScrewKind::kTorus, 23, 9}),
                         [](const ::testing::TestParamInfo<SceneCase>& info_in) {
                           return std::string(ScrewKindName(info_in.param.kind)) + "_rot" +
                                  std::to_string(static_cast<int>(info_in.param.lattice_rotation_deg)) + "_seed" +
                                  std::to_string(info_in.param.seed);
                         });

TEST(ScrewPhantom, LatticeRotationChangesTheVoxelsNotTheTruth) {
  ScrewPhantomOptions o;
  o.inclination_deg = 42;
  o.deviation_deg = 16;
  o.axis_point_W_mm = Eigen::Vector3d(1, 2, 3);
  const ScrewPhantom p0 = Make(o);
  o.lattice_rotation_deg = 17;
  const ScrewPhantom p1 = Make(o);
  const Eigen::Matrix3d D = Eigen::AngleAxisd(17 * kDeg, Eigen::Vector3d(1, 1, 1).normalized()).toRotationMatrix();
  EXPECT_LT((p1.labels.geometry.direction - D).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(p0.labels.geometry.direction, Eigen::Matrix3d::Identity());
  EXPECT_NE(p0.labels.data, p1.labels.data);
  // The same joint: the same volume to the voxelisation error, the same axis and true motions.
  EXPECT_NEAR(static_cast<double>(p1.moving_voxels), static_cast<double>(p0.moving_voxels), 0.02 * p0.moving_voxels);
  EXPECT_NEAR(static_cast<double>(p1.static_voxels), static_cast<double>(p0.static_voxels), 0.02 * p0.static_voxels);
  EXPECT_EQ(p0.axis_direction_W, p1.axis_direction_W);
  EXPECT_EQ(p0.axis_point_W_mm, p1.axis_point_W_mm);
  ASSERT_EQ(p0.truth.size(), p1.truth.size());
  for (size_t i = 0; i < p0.truth.size(); ++i) {
    // The centre of mass moves with the voxelisation; the world motion does not.
    const Eigen::Isometry3d M0 = PoseToWorldMotion(p0.truth[i].pose, p0.origin_W_mm, Eigen::Matrix3d::Identity());
    const Eigen::Isometry3d M1 = PoseToWorldMotion(p1.truth[i].pose, p1.origin_W_mm, Eigen::Matrix3d::Identity());
    EXPECT_LT((M0.matrix() - M1.matrix()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((p0.truth[i].pose.tail<3>() - p1.truth[i].pose.tail<3>()).cwiseAbs().maxCoeff(), 1e-14);
  }
  EXPECT_LT((p0.origin_W_mm - p1.origin_W_mm).norm(), 0.1);  // the COM moves by a small fraction of h
}

TEST(ScrewPhantom, DeterministicPerSeed) {
  ScrewPhantomOptions o;
  o.kind = ScrewKind::kTorus;
  o.voxel_mm = 0.75;
  o.seed = 7;
  const ScrewPhantom a = Make(o), b = Make(o);
  EXPECT_EQ(a.labels.data, b.labels.data);
  EXPECT_EQ(a.labels.geometry.origin_mm, b.labels.geometry.origin_mm);
  EXPECT_EQ(a.labels.geometry.dims, b.labels.geometry.dims);
  EXPECT_EQ(a.scene_toml, b.scene_toml);
  EXPECT_EQ(a.truth_json, b.truth_json);
  // The offset is sub-voxel, along each lattice axis.
  EXPECT_LE((a.lattice_direction.transpose() * a.lattice_offset_W_mm).cwiseAbs().maxCoeff(), 0.5 * o.voxel_mm);
  EXPECT_GT(a.lattice_offset_W_mm.norm(), 0);

  o.seed = 8;
  const ScrewPhantom c = Make(o);
  // Another voxelisation of the same joint: its centre of mass differs.
  EXPECT_GT((c.origin_W_mm - a.origin_W_mm).norm(), 1e-6);
  EXPECT_EQ(c.axis_direction_W, a.axis_direction_W);

  // Seed 0: no offset, so the axis point c is a lattice point.
  o.seed = 0;
  const ScrewPhantom z = Make(o);
  EXPECT_EQ(z.lattice_offset_W_mm, Eigen::Vector3d::Zero());
  const Eigen::Vector3d ijk = z.labels.geometry.WorldToIndex(o.axis_point_W_mm);
  EXPECT_LT((ijk - ijk.array().round().matrix()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(ScrewPhantom, BadOptionsNameTheField) {
  const auto field_of = [](const ScrewPhantomOptions& o) {
    const Expected<ScrewPhantom> p = MakeScrewPhantom(o);
    return p.ok() ? std::string("ok") : p.error().field;
  };
  ScrewPhantomOptions o;
  o.inclination_deg = 5;
  EXPECT_EQ(field_of(o), "inclination_deg");
  o = {};
  o.deviation_deg = std::nan("");
  EXPECT_EQ(field_of(o), "deviation_deg");
  o = {};
  o.voxel_mm = 0;
  EXPECT_EQ(field_of(o), "voxel_mm");
  o.voxel_mm = 2.0;  // more than half the 3 mm wall
  EXPECT_EQ(field_of(o), "voxel_mm");
  o = {};
  o.kind = ScrewKind::kTorus;
  o.torus_ring_radius_mm = 3;  // inside the tube
  EXPECT_EQ(field_of(o), "torus_ring_radius_mm");
  o = {};
  o.barrel_end_radius_mm = 7;  // wider than the middle
  EXPECT_EQ(field_of(o), "barrel_end_radius_mm");
  o = {};
  o.roll_by_deg = -2.5;  // away from `to`
  EXPECT_EQ(field_of(o), "roll_by_deg");
  // A shallow axis deviating far medially: its rotations reach only about −3° of roll
  // (tan roll = (a_y sin θ − a_z a_x (1 − cos θ)) / (cos θ + a_x² (1 − cos θ))).
  o = {};
  o.inclination_deg = 10;
  o.deviation_deg = -70;
  EXPECT_EQ(field_of(o), "roll_from_deg");
}

}  // namespace
}  // namespace jointsynth
