#pragma once
// Measured kinematics in: per-bone pose series, e.g. biplane fluoroscopy of a
// walking trial, and the moving body's pose on the fixed body that they imply, in the scene's pose
// parameters (sim/scene/pose.h, docs/method.md#pose).
//
// Two file formats, told apart by the first non-empty line:
//  - JMA text (Lenz lab, jma-subtalar-walk/SOURCE.md): one frame per line, 16 comma-separated numbers,
//    the row-major 4×4 homogeneous transform X_LF (bone file coordinates → lab, mm):
//      R11,R12,R13,tx,R21,R22,R23,ty,R31,R32,R33,tz,0,0,0,1
//  - CSV with the header `frame,m00,m01,...,m33` (the same 4×4, row-major, after a frame label, like
//    the rows of a run folder's transforms.csv whose first column is `step`).
// Blank lines are skipped (a trailing newline is fine), `\r\n` line ends are accepted, and so is a
// UTF-8 byte order mark at the start. A CSV's `frame` column holds whole numbers >= 0, increasing
// (each frame once); MeasuredMotions pairs the two files frame by frame and refuses files whose frame
// numbers differ (JMA's frames are numbered 1, 2, ... by line). A first line that is neither the CSV
// header nor 16 numbers is refused as such (field `columns`).
//
// Magnitudes: a translation over kMaxLabTranslationMm (100 m) in a file, or a moving bone more than
// kMaxRelativeTranslationMm (1 m) from the fixed one in some frame, is refused (metres, or a broken
// export, not a joint).
//
// Every matrix is checked: finite numbers, last row 0,0,0,1 (to 1e-9), and a rotation block R with
// |RᵀR − I| ≤ 1e-2 (the largest entry) and det R > 0. JMA's own matrices are off by up to 6e-3, so
// each accepted R is projected onto SO(3) by SVD (R = U·Vᵀ, the nearest rotation in the Frobenius
// norm) before use; anything worse is rejected.
//
// Errors are the one line our other readers give, `file:line: field: message`, with the field m00…m33
// (or `frame`, or `columns`): a wrong column count, a non-number, NaN or inf, a bad last row, a
// non-orthonormal or reflecting rotation, an empty file, a file that is not a regular file (a folder,
// a FIFO, a device) or is larger than 64 MiB, and (MeasuredMotions) unequal frame counts.
//
// The relative pose. With X_LC[k] and X_LT[k] the fixed (calcaneus) and moving (talus) bones' series
// (file coordinates → lab) and M_C, M_T the scene's placements of their files (mesh `transform`,
// file → world; the identity for label and shape bodies), the moving body's motion on the fixed body
// held at its placement is, in world coordinates,
//     motion_W[k] = M_C · X_LC[k]⁻¹ · X_LT[k] · M_T⁻¹          (placed talus → talus at frame k)
// When both bones share one transform M (the JMA and Lenz scenes) this is the conjugation by M of
// X_LC⁻¹·X_LT, the relative pose that SOURCE.md names. A similarity M (scale) is allowed as long as the
// product is rigid (both bones scaled alike). The pose is then WorldMotionToPose(motion_W, c, R_WN):
// [x y z roll pitch yaw] about the moving body's origin c, in the motion frame (|yaw| < 90°).

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "sim/scene/pose.h"
#include "sim/scene/scene.h"
#include "voxel/base/error.h"

namespace jointsynth {

/// The largest input file a kinematics reader accepts (64 MiB).
inline constexpr std::uintmax_t kMaxKinematicsFileBytes = 64ull << 20;
/// The largest translation of a bone in the lab (mm, per coordinate): 100 m.
inline constexpr double kMaxLabTranslationMm = 1e5;
/// The largest distance of the moving bone from the fixed one (X_LC⁻¹·X_LT's translation, mm): 1 m.
inline constexpr double kMaxRelativeTranslationMm = 1000;
/// |RᵀR − I| (largest entry) above which a rotation is rejected rather than projected.
inline constexpr double kKinematicsOrthonormalTol = 1e-2;

enum class KinematicsFormat { kJma, kCsv };

/// One bone's pose series as read: X_LF per frame (bone file → lab, mm), rotation projected on SO(3).
struct PoseSeries {
  std::filesystem::path file;                 // as given
  KinematicsFormat format = KinematicsFormat::kJma;
  std::vector<Eigen::Isometry3d> X_LF;        // one per frame
  std::vector<std::string> frame_labels;      // CSV: the `frame` column as written; JMA: "1", "2", ...
  std::vector<int> lines;                     // the file line of each frame (for errors)
  double max_orthonormality_error = 0;        // the largest |RᵀR − I| met (before projection)
};

/// The nearest rotation to `m` (SVD, det +1). Pre: m is finite.
Eigen::Matrix3d ProjectToRotation(const Eigen::Matrix3d& m);

/// Reads one bone's series (format from the first non-empty line). Errors: see the file comment.
Expected<PoseSeries> ReadPoseSeries(const std::filesystem::path& file);
/// The same for text in memory; `file_for_messages` names it in errors.
Expected<PoseSeries> ParsePoseSeries(const std::string& text, const std::filesystem::path& file_for_messages);

/// One measured frame of the moving body on the fixed body.
struct MeasuredFrame {
  std::string label;                                    // the frame's label (the moving file's)
  Eigen::Isometry3d motion_W = Eigen::Isometry3d::Identity();  // placed moving body → frame k, world mm
  PoseVector pose = PoseVector::Zero();                 // the scene's pose parameters (mm, rad)
};

/// The file → world placement of a scene body: its mesh `transform`, or the identity.
Eigen::Matrix4d BodyFileToWorld(const BodySpec& body);

/// motion_W and the pose of every frame (file comment). Errors: unequal frame counts (naming the moving
/// file), a non-rigid product (bones scaled differently).
Expected<std::vector<MeasuredFrame>> MeasuredMotions(const Scene& scene, const PoseSeries& fixed,
                                                     const PoseSeries& moving);

}  // namespace jointsynth
