#pragma once
// Screw-joint phantoms with a known axis (docs/method.md#why-the-thesis-method-fails): a static block
// whose groove is a surface of revolution about a known oblique axis, and the matching convex moving
// body seated in it. Rotation about the axis is then the true path, so a synthesised path can be
// scored against an exact answer.
//
// World frame (the scene's): +y superior (vertical), +z anterior, +x medial, mm. The axis passes
// through c = axis_point_W_mm with direction
//   a = (cos A·sin B, sin A, cos A·cos B),  A = inclination_deg, B = deviation_deg,
// i.e. inclined A above the x–z plane and deviating B from +z towards +x, so that FitAxis /
// InclinationDeviation (sim/search/axis_fit.h) with superior +y, anterior +z, medial +x report exactly A, B.
//
// Local frame of the joint: a; n = the unit vector ⟂ a that points as upward as possible
// (n ∝ y − (y·a)a, so n·y = cos A); b = a × n (horizontal). A point p has the coordinates
//   s = (p − c)·a,  u = (p − c)·n,  v = (p − c)·b,  r = √(u² + v²) (distance from the axis),
//   φ = atan2(v, −u) (angle about the axis, 0 at the lowest direction −n).
// Every solid is a closed set (boundary included); a lattice point is occupied when its voxel centre
// lies in the solid (docs/method.md#voxel-conventions). g is the normal clearance between the bodies (the gap rule below).
//
// Posed for the scene's vertical (+y = sin A·a + cos A·n): the V0 search (docs/method.md#volume-constraint) moves the moving
// body only along y, so the joint must (1) hold the body when it is pressed down, and (2) let it be
// lifted straight up without jamming (the search backs off upwards when it starts in overlap). Both
// kinds are built so, for 25° ≤ A ≤ 60° (and the generator accepts 10°–80°):
//
// kBarrel (default). Groove profile ρ(s) = ρ0 − k·s², |s| ≤ L/2, k = (ρ0 − ρ_e)/(L/2)² (ρ_e = the
// radius at the ends; the end slope is kL). The axis lies in the block's top face (the plane u = 0,
// normal n); the groove is the part of the barrel below it.
//   static = { −(L/2 + w) ≤ s ≤ L/2, −(ρ0 + w) ≤ u ≤ 0, |v| ≤ ρ0 + w }  minus  { |s| ≤ L/2, r ≤ ρ(s) }
//   moving = { |s| ≤ L/2 − g, r ≤ ρ(s) − g·√(1 + ρ'(s)²) }   (the whole solid of revolution)
// w = wall_mm. The barrel profile leaves no congruent motion but rotation about a. The groove is
// closed at its lower end (s = −L/2) by a flat end wall ⟂ a (itself a surface of revolution) and open
// at the upper end, where the block ends:
//  (1) pressing down has an axial component sin A, which the barrel's flanks alone could hold only if
//      kL > tan A (1.73 at 60°: a spindle); the lower end wall's normal +a, with the groove bottom's n,
//      spans a cone containing +y for every A in (0°, 90°), so pressing drives the body into the seat;
//  (2) lifting moves the body up the axis, away from the lower wall and out of the open upper end; in
//      each cross-section ⟂ a the lift is along n, the half disc's opening. Only the narrowing of the
//      upper half makes the body brush the groove, by at most (kL·tan A)²·ρ_e/4 (0.20 mm at 60°, 0.05
//      mm at 42°, with kL = 0.25), which the gap clears (below).
// barrel_closed_upper_end = true adds the upper end wall (static s up to L/2 + w): the joint is then
// also confined up the axis, but any wall against +a meets a vertical lift (its normal −a has
// −a·y = −sin A < 0), so the V0 search cannot back off from an overlapping start and rotated poses
// come out infeasible (measured: 0 of 9 steps feasible at A = 42° and 60°). Hence the default false.
//
// kTorus. A tube of radius r_t about the ring of radius R_t centred on c in the plane s = 0. With
// d_ring = √((r − R_t)² + s²) the distance from the ring, and the cone K = { r ≥ R_t + s·tan A } (a
// surface of revolution about a through the ring; at φ = 0 it is the horizontal plane through the
// ring's lowest point q = c − R_t·n),
//   static = { r_t < d_ring ≤ r_t + w, in K, |φ| ≤ Φ_g }     (a trough: a thick toroidal shell cut by K)
//   moving = { d_ring ≤ r_t − g, |φ| ≤ Φ_m }                  (an arc of the tube, flat end caps)
// The groove, the half tube on K's side, is the same at every φ, so rotating the arc about a keeps it
// congruent. Φ_m = torus_arc_deg/2; Φ_g = Φ_m + (the largest rotation about a of the roll sweep) + 10°,
// so the arc stays in the groove over the whole sweep.
//  (1) Pressed down, the arc seats at the tube's lowest point; the groove's normals (a half circle
//      about +y in the a–n plane at φ = 0) contain +y for every A.
//  (2) At φ = 0 the lift is exactly the groove's opening direction (the cut is horizontal); at the
//      arc's other angles it tilts by δ = atan(tan A / cos φ) − A past it, which brushes the groove by
//      at most r_t·δ²/4 (0.015 mm at 42°), which the gap clears.
// The outer half of the tube (cut by the cylinder r = R_t) would jam when lifted at A from its opening.
// A torus tube has a weak extra mode (docs/validation.md#screw-joint-phantoms): a near-symmetry about its own centreline.
//
// The gap g = max(gap_vox·h, h/4 + 1.25·brush), brush being the bound of (2) for the kind (over the
// arc's angles in the whole roll sweep, for the torus): the lift's brush is cleared by a quarter more
// than its bound plus a quarter voxel. The gap is kept small on purpose: inside a uniform gap g the
// moving body can rattle (tilt by up to about g over its half length) and the criterion's optimum
// within that rattle space is not the concentric pose, which tilts the recovered axis by as much
// (measured: g = 0.75 mm left 1–5° axis errors on barrels, g = 0.25 mm 0.5–0.7°). With the defaults
// (gap_vox = 0.5, h = 0.5) g = 0.25 mm for A ≤ 45° and 0.42 mm at A = 60°. The thesis's kernel
// reaches one voxel (docs/method.md#overlap-volume), so with g < h its V is already > 0 at the scanned pose and its V0
// search starts by backing off upwards; the robust measures' reach is about half a voxel beyond the
// smooth surfaces.
//
// Both bodies are voxelised on ONE world lattice, like two labels of one scan: lattice points
//   p(m) = c + o + D·h·m,  m integer,
// D = the lattice rotation (lattice_rotation_deg about lattice_rotation_axis_W, by default the fixed
// oblique world direction (1, 1, 1)/√3, so that no lattice axis stays aligned with the world or the
// joint), o = D·h·ξ with
// ξ ∈ [−½, ½)³ drawn from `seed` (seed 0: ξ = 0, so c is a lattice point). The label map holds the
// smallest index box around both bodies plus 2 empty voxels, spacing h, direction D (a rotation) and
// origin = the world position of its voxel (0, 0, 0): p_W = origin + D·h·ijk (voxel/imaging/volume.h; the
// world coordinates are stored as they are, so GridFromLabels turns D into the grid pose X_WG).
// Labels: 1 = static block, 2 = moving body. The bodies' voxel sets are disjoint (the solids are g
// apart, so no voxel centre lies in both).
//
// Sizes (defaults, mm, independent of h): barrel ρ0 = 6, ρ_e = 5 (end slope kL = 0.25), L = 16, w = 3
// (block 19 × 18 × 9 mm, moving barrel 14.5 mm long at h = 0.5); torus R_t = 12, r_t = 4, arc 120°,
// w = 3 (the trough 7 mm in cross-section radius). The arc is long so that the torus's weak mode, a
// rotation about its own centreline, moves the arc's ends by R_t(1 − cos 60°) = 6 mm per radian
// against the trough (a 50° arc: 1.1 mm per radian, and the robust method drifted along that mode by
// up to 35° of pitch, missing the axis by 6–37°; 90°: 1.1–4.9°; 120°: 0.4–2.2°).
//
// The scene (ScrewPhantom::scene_toml, written as DIR/scene.toml): a roll-step simulation from
// roll_from_deg to roll_to_deg by roll_by_deg, both bodies from DIR/labels.nii.gz, the moving origin
// at its centre of mass, [frame] vertical +y, horizontal +x, [anatomy] superior +y, anterior +z,
// medial +x (so a perfect result reports exactly A and B); no `method` key (the default method). It is
// a SceneSpec printed by the one scene writer, PrintSceneToml (sim/scene/scene_file.h), with the keys
// below and each one's reason as a comment; the label map is named relatively (labels.nii.gz), so the
// folder can be moved or copied as a unit. Every value is rounded to 10 significant digits (file
// units) before it goes into the spec: the precision these scenes have always had, so that their
// results do not change. Its parameters, and why:
//  - v0_mm3 = v0_shell_fraction (0.05) × the contact shell volume, the groove's surface area (analytic:
//    the half barrel's lateral area π∫ρ√(1 + ρ'²)ds plus the half-disc end wall πρ_e²/2; the half
//    tube's area r_t·(π·R_t + 2·r_t·cos A) per radian over the moving arc's angle) times h. A small fraction, so that the pressed pose stays within a fraction
//    of a voxel of the true seat, yet dozens of voxels' worth, so that contact is not one voxel pair.
//  - step_mm = −h/4 (a quarter voxel: the bracket is fine enough for the regula falsi to converge in
//    a few steps), accuracy_mm = h/100, maximum_mm = 4 mm + 4·g (the search starts one gap above the
//    seat, initial vertical = g; V0 is met within about 2 g, or after a back-off of a few voxels; the
//    slack covers the optimiser's excursions).
//  - gradient_step: h/4 for horizontal and depth, and for pitch and yaw the angle that moves the
//    moving body's farthest voxel from its origin by h/4 (h / (4 r_max) in degrees). The robust
//    measures are smooth at that scale, and the true peak of f is about a voxel wide: differences of
//    a whole voxel straddled it (measured on barrel 60/30: h → 3.3°, h/2 → 1.8°, h/4 → 0.5° error).
//  - capture_scale = 8: the tracker's capture cross spans ±8 difference intervals, ±2 voxels.
//
// Failure: options out of range (inclination outside [10°, 80°], |deviation| > 80°, h ≤ 0 or larger
// than half the smallest feature (w, ρ_e, r_t), sizes ≤ 0 or inconsistent (R_t ≤ r_t + w), a gap that
// leaves no moving body, a roll sweep that the axis cannot produce (a shallow axis deviating far
// cannot roll 10°), a torus groove that would pass 175° about the axis) return an Error whose field
// names the option (file "phantom-joint", line 0).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "sim/scene/pose.h"
#include "voxel/base/error.h"
#include "voxel/imaging/volume.h"

namespace jointsynth {

enum class ScrewKind { kBarrel, kTorus };

/// "barrel" / "torus".
const char* ScrewKindName(ScrewKind kind);

struct ScrewPhantomOptions {
  ScrewKind kind = ScrewKind::kBarrel;
  double inclination_deg = 42.0;  // A
  double deviation_deg = 16.0;    // B
  double voxel_mm = 0.5;          // h
  double lattice_rotation_deg = 0.0;
  Eigen::Vector3d lattice_rotation_axis_W = Eigen::Vector3d::Ones().normalized();  // non-zero
  uint64_t seed = 0;              // 0: no sub-voxel lattice offset
  Eigen::Vector3d axis_point_W_mm = Eigen::Vector3d::Zero();  // c

  double gap_vox = 0.5;           // the least gap, in voxels (the gap rule above may widen it)
  double wall_mm = 3.0;           // w
  // kBarrel
  double barrel_radius_mm = 6.0;       // ρ0 (at s = 0)
  double barrel_end_radius_mm = 5.0;   // ρ_e = ρ(±L/2)
  double barrel_length_mm = 16.0;      // L, the groove's length
  bool barrel_closed_upper_end = false;  // an end wall at s = +L/2 too: blocks a vertical lift (header)
  // kTorus
  double torus_ring_radius_mm = 12.0;  // R_t
  double torus_tube_radius_mm = 4.0;   // r_t
  double torus_arc_deg = 120.0;        // the moving arc's angle about the axis (2·Φ_m)

  // The scene's roll sweep (degrees) and V0.
  double roll_from_deg = -10.0, roll_to_deg = 10.0, roll_by_deg = 2.5;
  double v0_shell_fraction = 0.05;
};

/// One step of the roll sweep: the true pose (sim/scene/pose.h; relative to the placement, motion frame
/// = world, about the moving body's centre of mass), and the rotation about the axis it is.
struct ScrewTruthStep {
  double roll_deg = 0;
  double axis_angle_rad = 0;   // rotation about +axis_direction_W
  PoseVector pose;             // mm, radians
};

struct ScrewPhantom {
  ScrewPhantomOptions options;
  LabelImage labels;                       // 1 static block, 2 moving body
  Eigen::Vector3d axis_direction_W;        // a, unit
  Eigen::Vector3d axis_point_W_mm;         // c
  Eigen::Vector3d face_normal_W;           // n (the barrel's top-face normal; ⟂ a, most upward)
  Eigen::Matrix3d lattice_direction;       // D (= labels.geometry.direction)
  Eigen::Vector3d lattice_offset_W_mm;     // o
  Eigen::Vector3d origin_W_mm;             // the moving body's centre of mass (mean voxel centre)
  double gap_mm = 0;                       // g, by the gap rule
  double moving_max_radius_mm = 0;         // r_max: farthest moving voxel centre from origin_W_mm
  int64_t static_voxels = 0, moving_voxels = 0;
  double groove_half_angle_deg = 0;        // kTorus: Φ_g; kBarrel: 0
  double shell_area_mm2 = 0;               // the groove surface used for V0
  double v0_mm3 = 0;
  std::vector<ScrewTruthStep> truth;       // one per step of the roll sweep
  std::string scene_toml;                  // DIR/scene.toml
  std::string truth_json;                  // DIR/truth.json
};

/// The unit axis direction a(A, B) of the convention above.
Eigen::Vector3d ScrewAxisDirection(double inclination_rad, double deviation_rad);


/// Builds the phantom: labels, truth, scene and truth files' text. Errors: see the file comment.
Expected<ScrewPhantom> MakeScrewPhantom(const ScrewPhantomOptions& options);

/// Writes DIR/labels.nii.gz, DIR/scene.toml and DIR/truth.json, each atomically, creating DIR if
/// needed. Without `force`, an existing one of the three files is an Error (nothing is written).
Expected<bool> WriteScrewPhantom(const ScrewPhantom& phantom, const std::filesystem::path& dir, bool force);

/// The rotation angle θ about +axis_direction_W whose pose has roll component roll_rad (the 1-D
/// equation roll(θ) = roll_rad, solved to round-off on the branch through θ = 0, where
/// d roll/dθ = a_y). Pre: a_y ≥ sin 5°, |roll_rad| < 90°, a solution with |θ| < 175° exists
/// (JOINTSYNTH_DEMAND; MakeScrewPhantom checks its sweep first).
double AxisAngleForRoll(const Eigen::Vector3d& axis_direction_W, double roll_rad);

/// The true pose (sim/scene/pose.h, relative to the placement, motion frame = world) for a stepped roll:
/// the rotation about the line (axis_point_W_mm, axis_direction_W) by AxisAngleForRoll, expressed
/// about origin_W_mm (the moving body's centre of mass). Its roll component equals roll_rad.
PoseVector TruePoseForRoll(const Eigen::Vector3d& axis_direction_W, const Eigen::Vector3d& axis_point_W_mm,
                           const Eigen::Vector3d& origin_W_mm, double roll_rad);

}  // namespace jointsynth
