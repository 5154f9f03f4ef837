#include "voxel/contact/winkler_layer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tests/voxel/contact/winkler_fixtures.h"
#include "voxel/contact/signed_distance_field_view.h"
#include "voxel/distance/signed_distance_field.h"
#include "voxel/support/parallel.h"
#include "voxel/geometry/mesh_voxelize.h"

namespace jointsynth {
namespace {

using winkler_test::BallField;
using winkler_test::MakeSphereBody;
using winkler_test::PlaneField;

// The moving sphere's grid frame placed so that its centre sits at centre_F (no rotation).
Eigen::Isometry3d PlaceCentre(const winkler_test::SphereBody& s, const Eigen::Vector3d& centre_F) {
  const Eigen::Vector3d centre_G = s.body.grid().X_WG().inverse() * Eigen::Vector3d::Zero();
  return Eigen::Isometry3d(Eigen::Translation3d(centre_F - centre_G));
}

double LongestEdge_mm(const TriangleMesh& mesh) {
  double longest = 0;
  for (const auto& t : mesh.triangles)
    for (int e = 0; e < 3; ++e)
      longest = std::max(longest, (mesh.vertices[t[e]] - mesh.vertices[t[(e + 1) % 3]]).norm());
  return longest;
}

TEST(SurfaceSamples, AreasSumToTheMeshAreaAndNormalsPointOut) {
  const auto s = MakeSphereBody(6.0, 4, 0.5);
  EXPECT_NEAR(s.samples.total_area_mm2(), SurfaceArea_mm2(s.mesh_G), 1e-9 * SurfaceArea_mm2(s.mesh_G));
  EXPECT_EQ(s.samples.size(), static_cast<int64_t>(s.mesh_G.vertices.size()));
  const Eigen::Vector3d centre_G = s.body.grid().X_WG().inverse() * Eigen::Vector3d::Zero();
  for (int64_t i = 0; i < s.samples.size(); ++i) {
    const Eigen::Vector3d radial = (s.samples.points_G_mm()[i] - centre_G).normalized();
    EXPECT_GT(s.samples.normals_G()[i].dot(radial), 0.999);  // a vertex normal of a fine icosphere
  }
  // Every sample lies within its brick's box grown by the slack, which is under a voxel.
  EXPECT_LT(s.samples.slack_mm(), 0.5);
  const double h = s.body.voxel_mm();
  const auto& bricks = s.body.bricks().bricks();
  for (size_t b = 0; b < bricks.size(); ++b)
    for (int32_t i = s.samples.brick_first()[b]; i < s.samples.brick_first()[b + 1]; ++i) {
      const Eigen::Vector3d p = s.samples.points_G_mm()[i];
      const Eigen::Vector3d lo = (bricks[b].lo.cast<double>().array() - 0.5) * h - s.samples.slack_mm() - 1e-12;
      const Eigen::Vector3d hi = (bricks[b].hi.cast<double>().array() + 0.5) * h + s.samples.slack_mm() + 1e-12;
      EXPECT_TRUE((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all());
    }
}

TEST(SurfaceSamples, RefusesASurfaceThatIsNotTheBody) {
  auto s = MakeSphereBody(4.0, 3, 0.5);
  TriangleMesh far = s.mesh_G;
  for (auto& v : far.vertices) v += Eigen::Vector3d(20, 0, 0);
  const auto r = SurfaceSamples::Build(far, s.body, 1.0);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("do not describe the same body"), std::string::npos);
}

// A box 24 x 20 x 16 mm about the origin written as 12 triangles, outward faces.
TriangleMesh CoarseBox() {
  const Eigen::Vector3d half(12, 10, 8);
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(), (i & 4) ? half.z() : -half.z());
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

// A coarse mesh is bisected down to the sample spacing: the area is kept, no edge is left longer, and
// the samples integrate z² over the box's surface like the analytic integral
//   top and bottom 2·(24·20)·8² + sides x = ±12: 2·20·∫z²dz + sides y = ±10: 2·24·∫z²dz (z ∈ [−8, 8])
// = 61440 + 40·1024/3 + 48·1024/3 = 91477.3 mm⁴ (the box's 8 corners alone would give 2368·64 = 151552).
// A mesh whose edges are all short enough is left exactly as it is.
TEST(SurfaceSamples, CoarseMeshIsRefinedToTheSampleSpacing) {
  const TriangleMesh box = CoarseBox();
  const TriangleMesh fine = RefineForSampling(box, 1.0);
  EXPECT_LE(LongestEdge_mm(fine), 1.0);
  EXPECT_NEAR(SurfaceArea_mm2(fine), 2368.0, 1e-9);
  const TriangleMesh same = RefineForSampling(box, 40.0);
  EXPECT_EQ(same.vertices, box.vertices);
  EXPECT_EQ(same.triangles, box.triangles);

  const VoxelBody body("box", VoxelizeMesh(box, 1.0).value());
  TriangleMesh box_G = box;
  for (Eigen::Vector3d& v : box_G.vertices) v = body.grid().X_WG().inverse() * v;
  const Expected<SurfaceSamples> s = SurfaceSamples::Build(box_G, body, 2.0);
  ASSERT_TRUE(s.ok()) << s.error().ToString();
  EXPECT_NEAR(s->total_area_mm2(), 2368.0, 1e-9);
  EXPECT_GT(s->size(), 2368);  // at least one sample per mm² of surface, give or take
  double z2 = 0;
  for (int64_t i = 0; i < s->size(); ++i) z2 += s->areas_mm2()[i] * std::pow((body.grid().X_WG() * s->points_G_mm()[i]).z(), 2);
  EXPECT_NEAR(z2, 61440.0 + 88.0 * 1024.0 / 3.0, 0.01 * 91477.3);
}

// A sphere of radius R pressed by δ into a layer of thickness h on the plane z = 0 (s = z). The
// sphere's area element is 2πR·dz (Archimedes), so with p = h − z on the cap z < h:
//   load F = ∫ p dA = πRδ²,  U = ½∫ p² dA = πRδ³/3,  contact area = 2πRδ (the cap),
//   contact circle radius √(2Rδ − δ²).
// The samples integrate over an inscribed icosphere (vertex quadrature), so the tolerance is the
// quadrature's: measured below 1% at 5 subdivisions for δ ≥ 0.2 mm, and it shrinks with refinement.
TEST(WinklerLayer, SphereOnAPlaneMatchesTheAnalyticLoadAndEnergy) {
  const double R = 10.0, h = 1.5;
  const PlaneField plane(Eigen::Vector3d::UnitZ(), 0.0);
  double previous_error = 1;
  for (int levels : {4, 5}) {
    const auto s = MakeSphereBody(R, levels, 0.5);
    for (double delta : {0.2, 0.4, 0.8}) {
      WinklerQuery q;
      q.X_FM = PlaceCentre(s, {0, 0, R + h - delta});
      q.origin_F_mm = {0, 0, R + h - delta};
      q.load_direction_F = -Eigen::Vector3d::UnitZ();
      const WinklerResult r = EvaluateWinklerLayer(plane, s.samples, WinklerLayer{h, 0.0}, q);
      const double F = M_PI * R * delta * delta, U = M_PI * R * delta * delta * delta / 3;
      const double tol = levels == 5 ? 0.01 : 0.04;
      EXPECT_NEAR(r.load_mm3, F, tol * F) << levels << " " << delta;
      EXPECT_NEAR(r.energy_mm4, U, tol * U) << levels << " " << delta;
      // The contact area counts whole samples, so it is off by up to one ring of them along the contact
      // circle: its perimeter times the longest edge.
      const double ring_mm2 = 2 * M_PI * std::sqrt(2 * R * delta - delta * delta) * LongestEdge_mm(s.mesh_G);
      EXPECT_NEAR(r.contact_area_mm2, 2 * M_PI * R * delta, ring_mm2);
      EXPECT_NEAR(r.peak_penetration_mm, delta, 1e-9);
      // The force is vertical and the moment about the centre vanishes by symmetry.
      EXPECT_NEAR(r.force_F_mm3.head<2>().norm(), 0, 1e-9 * F * 100);
      EXPECT_NEAR(r.moment_F_mm4.norm(), 0, 1e-6 * F * R);
      // ∂²U/∂τ² = ∫[p > 0] dA = the cap area for a plane (H = 0).
      EXPECT_DOUBLE_EQ(r.load_slope_mm2, r.contact_area_mm2);
      if (delta == 0.4) {
        const double err = std::abs(r.load_mm3 - F) / F;
        EXPECT_LT(err, previous_error);  // refinement helps
        previous_error = err;
      }
    }
  }
}

TEST(WinklerLayer, ContactCircleRadius) {
  const double R = 10.0, h = 1.5, delta = 0.5;
  const auto s = MakeSphereBody(R, 5, 0.5);
  const PlaneField plane(Eigen::Vector3d::UnitZ(), 0.0);
  const Eigen::Isometry3d X_FM = PlaceCentre(s, {0, 0, R + h - delta});
  double widest = 0;
  for (int64_t i = 0; i < s.samples.size(); ++i) {
    const Eigen::Vector3d x = X_FM * s.samples.points_G_mm()[i];
    if (plane.Distance_mm(x) < h) widest = std::max(widest, x.head<2>().norm());
  }
  // The widest contacting vertex lies within one vertex spacing (~0.4 mm at 5 subdivisions, R = 10)
  // inside the analytic circle.
  const double radius = std::sqrt(2 * R * delta - delta * delta);
  EXPECT_LE(widest, radius + 1e-9);
  EXPECT_GT(widest, radius - 0.4);
}

// The derivatives against central differences of the layer itself, on a curved fixed body (a ball),
// so that the Hessian terms matter. The moving sphere sits off-centre and tilted.
// Both layers: the plain one (ε = 0) and the default soft onset.
struct Derivatives : ::testing::TestWithParam<double> {
  const double R = 6.0, h = 1.5;
  const WinklerLayer layer{h, GetParam()};
  winkler_test::SphereBody s = MakeSphereBody(R, 4, 0.5);
  BallField ball{{0.3, -0.2, -9.0}, 9.0};
  Eigen::Vector3d d = Eigen::Vector3d(0.2, -0.1, -1.0).normalized();
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  Eigen::Vector3d c;

  void SetUp() override {
    const Eigen::Vector3d centre_F(1.0, 0.5, R + h - 0.6);
    base = PlaceCentre(s, centre_F);
    base.rotate(Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 2, 3).normalized()));  // about the grid origin
    c = base * (s.body.grid().X_WG().inverse() * Eigen::Vector3d::Zero());     // the sphere's centre in F
  }
  WinklerResult At(const Eigen::Vector3d& v, const Eigen::Vector3d& w) const {
    WinklerQuery q;
    // Translate by v and rotate by the rotation vector w about c.
    const Eigen::AngleAxisd rot(w.norm(), w.norm() > 0 ? Eigen::Vector3d(w.normalized()) : Eigen::Vector3d::UnitX());
    q.X_FM = Eigen::Translation3d(c + v) * rot * Eigen::Translation3d(-c) * base;
    q.origin_F_mm = c + v;
    q.load_direction_F = d;
    return EvaluateWinklerLayer(ball, s.samples, layer, q);
  }
};

TEST_P(Derivatives, EnergyLoadAndMixedTermsMatchFiniteDifferences) {
  const WinklerResult r0 = At(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  ASSERT_GT(r0.samples_in_contact, 50);
  const double e = 1e-5;
  // ∂U/∂τ = load; ∂²U/∂τ² = load_slope (τ along d).
  const double dU_tau = (At(e * d, {0, 0, 0}).energy_mm4 - At(-e * d, {0, 0, 0}).energy_mm4) / (2 * e);
  EXPECT_NEAR(r0.load_mm3, dU_tau, 1e-5 * std::abs(r0.load_mm3));
  const double dL_tau = (At(e * d, {0, 0, 0}).load_mm3 - At(-e * d, {0, 0, 0}).load_mm3) / (2 * e);
  // The load's own derivative jumps where a sample enters the layer; e = 1e-5 mm crosses few of them.
  EXPECT_NEAR(r0.load_slope_mm2, dL_tau, 2e-3 * std::abs(r0.load_slope_mm2));
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d u = Eigen::Vector3d::Unit(k);
    // ∂U/∂v = −F, ∂U/∂ω = −M.
    const double dU_v = (At(e * u, {0, 0, 0}).energy_mm4 - At(-e * u, {0, 0, 0}).energy_mm4) / (2 * e);
    const double dU_w = (At({0, 0, 0}, e * u).energy_mm4 - At({0, 0, 0}, -e * u).energy_mm4) / (2 * e);
    EXPECT_NEAR(-r0.force_F_mm3[k], dU_v, 1e-5 * r0.force_F_mm3.norm()) << k;
    EXPECT_NEAR(-r0.moment_F_mm4[k], dU_w, 1e-5 * r0.moment_F_mm4.norm() + 1e-6) << k;
    // ∂²U/∂τ∂v = Σv_i, ∂²U/∂τ∂ω = Σ(x − c) × v_i: derivatives of the load (∂U/∂τ).
    const double dL_v = (At(e * u, {0, 0, 0}).load_mm3 - At(-e * u, {0, 0, 0}).load_mm3) / (2 * e);
    const double dL_w = (At({0, 0, 0}, e * u).load_mm3 - At({0, 0, 0}, -e * u).load_mm3) / (2 * e);
    EXPECT_NEAR(r0.load_slope_force_F_mm2[k], dL_v, 2e-3 * r0.load_slope_force_F_mm2.norm()) << k;
    EXPECT_NEAR(r0.load_slope_moment_F_mm3[k], dL_w, 2e-3 * r0.load_slope_moment_F_mm3.norm()) << k;
  }
}

TEST_P(Derivatives, BitwiseTheSameOnAnyTeamAndWithAMaskThatKeepsTheContact) {
  WinklerQuery q;
  q.X_FM = base;
  q.origin_F_mm = c;
  q.load_direction_F = d;
  std::vector<LayerSampleAlong> along1, along3;
  q.along = &along1;
  q.along_reach_mm = 1.0;
  const WinklerResult r1 = EvaluateWinklerLayer(ball, s.samples, layer, q);
  WorkerTeam team(3);
  q.team = &team;
  q.along = &along3;
  const WinklerResult r3 = EvaluateWinklerLayer(ball, s.samples, layer, q);
  EXPECT_EQ(r1.energy_mm4, r3.energy_mm4);
  EXPECT_EQ(r1.force_F_mm3, r3.force_F_mm3);
  EXPECT_EQ(r1.moment_F_mm4, r3.moment_F_mm4);
  EXPECT_EQ(r1.load_slope_moment_F_mm3, r3.load_slope_moment_F_mm3);
  ASSERT_EQ(along1.size(), along3.size());
  for (size_t i = 0; i < along1.size(); ++i) EXPECT_EQ(along1[i].distance_mm, along3[i].distance_mm);
  // A mask dropping every brick without a sample below h + 1 mm changes no bit.
  std::vector<uint8_t> mask(s.body.bricks().bricks().size(), 0);
  for (size_t b = 0; b < mask.size(); ++b)
    for (int32_t i = s.samples.brick_first()[b]; i < s.samples.brick_first()[b + 1]; ++i)
      if (ball.Distance_mm(base * s.samples.points_G_mm()[i]) < h + 1.0) mask[b] = 1;
  EXPECT_LT(std::count(mask.begin(), mask.end(), 1), static_cast<long>(mask.size()));
  q.team = nullptr;
  q.along = nullptr;
  q.moving_brick_mask = &mask;
  const WinklerResult rm = EvaluateWinklerLayer(ball, s.samples, layer, q);
  EXPECT_EQ(r1.energy_mm4, rm.energy_mm4);
  EXPECT_EQ(r1.force_F_mm3, rm.force_F_mm3);
  EXPECT_EQ(r1.load_slope_force_F_mm2, rm.load_slope_force_F_mm2);
}

INSTANTIATE_TEST_SUITE_P(PlainAndSoftOnset, Derivatives, ::testing::Values(0.0, 0.1));

// The same field without its cell bound: DistanceLowerBound_mm falls back to Distance_mm, so every
// sample is interpolated (the layer as it was before the bound).
class UnboundedView final : public DistanceField {
 public:
  explicit UnboundedView(const SignedDistanceField& f) : f_(f) {}
  DistanceSample Evaluate(const Eigen::Vector3d& p, bool want_hessian) const override { return f_.Evaluate(p, want_hessian); }
  double Distance_mm(const Eigen::Vector3d& p) const override { return f_.Distance_mm(p); }
  double band_inside_mm() const override { return f_.band_inside_mm(); }
  double band_outside_mm() const override { return f_.band_outside_mm(); }

 private:
  const SignedDistanceField& f_;
};

// The fixed body of the culling tests: a ball of radius 9 mm whose top is at the origin (an
// icosphere, so that its tricubic field has the kinks of a real mesh).
TriangleMesh BallUnderTheSphere() {
  mesh_test::SubdividedIcosahedron ico = mesh_test::SubdivideIcosahedron(4);
  TriangleMesh ball;
  for (const auto& v : ico.vertices) ball.vertices.push_back(Eigen::Vector3d(0.3, -0.2, -9.0) + 9.0 * v.normalized());
  ball.triangles = ico.triangles;
  return ball;
}

void ExpectSameBits(const WinklerResult& a, const WinklerResult& b, const std::vector<LayerSampleAlong>& along_a,
                    const std::vector<LayerSampleAlong>& along_b) {
  EXPECT_EQ(a.energy_mm4, b.energy_mm4);
  EXPECT_EQ(a.force_F_mm3, b.force_F_mm3);
  EXPECT_EQ(a.moment_F_mm4, b.moment_F_mm4);
  EXPECT_EQ(a.load_mm3, b.load_mm3);
  EXPECT_EQ(a.load_slope_mm2, b.load_slope_mm2);
  EXPECT_EQ(a.load_slope_force_F_mm2, b.load_slope_force_F_mm2);
  EXPECT_EQ(a.load_slope_moment_F_mm3, b.load_slope_moment_F_mm3);
  EXPECT_EQ(a.contact_area_mm2, b.contact_area_mm2);
  EXPECT_EQ(a.penetration_area_mm3, b.penetration_area_mm3);
  EXPECT_EQ(a.peak_penetration_mm, b.peak_penetration_mm);
  EXPECT_EQ(a.min_gap_mm, b.min_gap_mm);
  EXPECT_EQ(a.samples_visited, b.samples_visited);
  EXPECT_EQ(a.samples_in_contact, b.samples_in_contact);
  EXPECT_EQ(a.below_band, b.below_band);
  ASSERT_EQ(along_a.size(), along_b.size());
  for (size_t i = 0; i < along_a.size(); ++i) {
    EXPECT_EQ(along_a[i].distance_mm, along_b[i].distance_mm);
    EXPECT_EQ(along_a[i].slope, along_b[i].slope);
    EXPECT_EQ(along_a[i].curvature_mm, along_b[i].curvature_mm);
  }
}

// Skipping the samples whose cell bound puts them beyond the layer's reach changes no bit of any
// result, in contact and out of it, with and without the load solve's model, the smallest gap
// included: against the same field read without the bound. A sphere over a ball's distance field.
TEST(WinklerLayer, CellBoundCullingChangesNoBit) {
  const double R = 6.0, h = 1.5, reach = 1.0;
  const auto s = MakeSphereBody(R, 4, 0.5);
  const TriangleMesh ball = BallUnderTheSphere();
  const SignedDistanceFieldView bounded(SignedDistanceField::FromMesh(ball, SignedDistanceFieldOptions{}, 2).value());
  const UnboundedView unbounded(bounded.field());
  const WinklerLayer layer{h, 0.1};
  int skipped_nearest = 0, gap_cases = 0;
  // From pressed 0.8 mm into the layer to 2.2 mm clear of it.
  int in_contact = 0;
  for (int step = 0; step <= 30; ++step) {
    const double clear = -0.8 + 0.1 * step;
    const Eigen::Vector3d centre(0.7, 0.4, R + h + clear);
    WinklerQuery q;
    // The sphere turned about its centre (its samples are not symmetric).
    q.X_FM = Eigen::Translation3d(centre) * Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, -2, 1).normalized()) *
             Eigen::Translation3d(-centre) * PlaceCentre(s, centre);
    q.origin_F_mm = centre;
    q.load_direction_F = Eigen::Vector3d(0.1, 0.2, -1.0).normalized();
    for (const bool with_model : {false, true}) {
      for (const bool second : {false, true}) {
        std::vector<LayerSampleAlong> along_a, along_b;
        q.want_second = second;
        q.along_reach_mm = with_model ? reach : -1;
        q.along = with_model ? &along_a : nullptr;
        const WinklerResult a = EvaluateWinklerLayer(bounded, s.samples, layer, q);
        q.along = with_model ? &along_b : nullptr;
        const WinklerResult b = EvaluateWinklerLayer(unbounded, s.samples, layer, q);
        SCOPED_TRACE(testing::Message() << "clear " << clear << " model " << with_model << " second " << second);
        ExpectSameBits(a, b, along_a, along_b);
        if (with_model && second && a.samples_in_contact > 0) ++in_contact;
      }
    }
    // Is the nearest sample one whose bound skips it (the smallest gap then comes from the second look)?
    double nearest = std::numeric_limits<double>::infinity(), nearest_bound = nearest;
    for (const Eigen::Vector3d& p_G : s.samples.points_G_mm()) {
      const Eigen::Vector3d x = q.X_FM * p_G;
      const double d = bounded.Distance_mm(x);
      if (d < nearest) {
        nearest = d;
        nearest_bound = bounded.DistanceLowerBound_mm(x);
      }
    }
    ++gap_cases;
    if (nearest_bound >= h + reach) ++skipped_nearest;
  }
  EXPECT_EQ(gap_cases, 31);
  EXPECT_GE(in_contact, 8);       // pressed into the layer at the first eight heights at least
  EXPECT_GT(skipped_nearest, 3);  // the second look was exercised
}

// A pass over the candidates a full pass recorded (WinklerCandidates) gives bitwise the full pass's
// result at every slide along d that the margin serves, in both directions, on one thread and on a
// team, with the model and with the Hessian: the sums, the model samples and the contact counts; the
// smallest gap wherever it is below the model's reach (the only place it is used). A sphere over a
// ball's tricubic field, from pressed 0.7 mm into the layer to 0.9 mm clear of it.
TEST(WinklerLayer, CandidatePassGivesTheFullPassBits) {
  const double R = 6.0, h = 1.5, reach = 1.0;
  const auto s = MakeSphereBody(R, 4, 0.5);
  const TriangleMesh ball = BallUnderTheSphere();
  const SignedDistanceFieldView field(SignedDistanceField::FromMesh(ball, SignedDistanceFieldOptions{}, 2).value());
  const WinklerLayer layer{h, 0.1};
  const Eigen::Vector3d d = Eigen::Vector3d(0.1, 0.2, -1.0).normalized();
  WorkerTeam team(2);
  WinklerCandidates candidates;
  const double limit_mm = candidates.margin_mm / (2 * field.GradientBound());
  int compared = 0, gaps_compared = 0;
  int64_t read_full = 0, read_candidates = 0;
  for (int step = 0; step <= 8; ++step) {
    const double clear = -0.7 + 0.2 * step;
    const Eigen::Vector3d centre(0.7, 0.4, R + h + clear);
    // The sphere turned about its centre (its samples are not symmetric).
    const Eigen::Isometry3d X_FM = Eigen::Translation3d(centre) *
                                   Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, -2, 1).normalized()) *
                                   Eigen::Translation3d(-centre) * PlaceCentre(s, centre);
    for (WorkerTeam* on : {static_cast<WorkerTeam*>(nullptr), &team}) {
      WinklerQuery q;
      q.X_FM = X_FM;
      q.origin_F_mm = centre;
      q.load_direction_F = d;
      q.along_reach_mm = reach;
      q.team = on;
      std::vector<LayerSampleAlong> along_record, along_full, along_candidates;
      q.along = &along_record;
      q.candidates = &candidates;
      EvaluateWinklerLayer(field, s.samples, layer, q);  // records the candidates at this pose
      ASSERT_FALSE(candidates.empty());
      for (const double t : {0.0, 0.004, -0.004, 0.02, -0.02, 0.045, -0.045, limit_mm, -limit_mm}) {
        WinklerQuery slid = q;
        slid.X_FM = Eigen::Translation3d(t * d) * X_FM;
        slid.origin_F_mm = centre + t * d;
        slid.candidates = nullptr;
        slid.along = &along_full;
        const WinklerResult full = EvaluateWinklerLayer(field, s.samples, layer, slid);
        slid.candidates = &candidates;
        slid.candidates_travel_mm = std::abs(t);
        slid.along = &along_candidates;
        const WinklerResult part = EvaluateWinklerLayer(field, s.samples, layer, slid);
        SCOPED_TRACE(testing::Message() << "clear " << clear << " slide " << t << " team " << (on != nullptr));
        WinklerResult same = part;
        same.samples_visited = full.samples_visited;
        if (full.min_gap_mm < reach) {
          ++gaps_compared;
        } else {
          same.min_gap_mm = full.min_gap_mm;  // not used there: the caller makes a full pass
        }
        ExpectSameBits(full, same, along_full, along_candidates);
        ++compared;
        read_full += full.samples_visited;
        read_candidates += part.samples_visited;
      }
    }
  }
  EXPECT_EQ(compared, 9 * 9 * 2);
  EXPECT_GT(gaps_compared, compared * 3 / 4);
  std::printf("candidate passes examined %lld samples where the full passes visited %lld\n",
              static_cast<long long>(read_candidates), static_cast<long long>(read_full));
  EXPECT_LT(read_candidates, read_full);
}

// The soft onset on the sphere and plane: with p = h − z linear along the sphere's 2πR·dz area element,
// F = 2πR·e(δ) and U = 2πR·∫₀^δ e(p) dp, which for δ ≥ ε are
//   F = πR(δ² − εδ + ε²/3),   U = 2πR(δ³/6 − εδ²/4 + ε²δ/6 − ε³/24).
TEST(WinklerLayer, SoftOnsetMatchesItsClosedForm) {
  const double R = 10.0, h = 1.5, eps = 0.1;
  const auto s = MakeSphereBody(R, 5, 0.5);
  const PlaneField plane(Eigen::Vector3d::UnitZ(), 0.0);
  for (double delta : {0.2, 0.4, 0.8}) {
    WinklerQuery q;
    q.X_FM = PlaceCentre(s, {0, 0, R + h - delta});
    q.origin_F_mm = {0, 0, R + h - delta};
    q.load_direction_F = -Eigen::Vector3d::UnitZ();
    const WinklerResult r = EvaluateWinklerLayer(plane, s.samples, WinklerLayer{h, eps}, q);
    const double F = M_PI * R * (delta * delta - eps * delta + eps * eps / 3);
    const double U = 2 * M_PI * R * (delta * delta * delta / 6 - eps * delta * delta / 4 + eps * eps * delta / 6 -
                                     eps * eps * eps / 24);
    EXPECT_NEAR(r.load_mm3, F, 0.01 * F) << delta;  // the icosphere quadrature's tolerance, as above
    EXPECT_NEAR(r.energy_mm4, U, 0.01 * U) << delta;
  }
  // The density itself: continuous with continuous first and second derivatives at p = ε.
  const WinklerLayer layer{h, eps};
  const double below = eps * (1 - 1e-9), above = eps * (1 + 1e-9);
  EXPECT_NEAR(layer.Energy(below), layer.Energy(above), 2 * layer.Pressure(eps) * (above - below));  // its slope times the gap
  EXPECT_NEAR(layer.Pressure(below), layer.Pressure(above), 1e-9);
  EXPECT_NEAR(layer.Stiffness(below), layer.Stiffness(above), 1e-8);
  EXPECT_EQ(layer.Energy(0), 0.0);
  EXPECT_EQ(layer.Pressure(-1), 0.0);
  // Beyond ε, the plain Winkler layer of thickness h − ε/2: e' = p − ε/2.
  EXPECT_DOUBLE_EQ(layer.Pressure(0.7), 0.7 - 0.05);
}

}  // namespace
}  // namespace jointsynth
