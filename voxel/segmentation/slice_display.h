#pragma once
// Slice display of the thesis (§3.3.3, docs/method.md#modelling): colour maps from ramp waves or spline control
// points, constant or smooth shading, blending of the classification colour over the data, a
// highlighted structure, and a nested magnification stack. Produces an 8-bit RGB image; PNG output
// through libpng.
//
// Display coordinates of a slice (used by `jointsynth slice`, the studio and its clicks): column u
// runs left to right, row v top to bottom; voxel (u, v) covers [u, u+1) × [v, v+1).
//   sagittal (fixes i): u = j,  v = n_k − 1 − k   (superior up for an LPS-aligned scan)
//   coronal  (fixes j): u = i,  v = n_k − 1 − k
//   axial    (fixes k): u = i,  v = j             (anterior up)
//
// Colour of one voxel with value x and label l (then sampled into the output image):
//   t = clamp((x − window_lo)/(window_hi − window_lo), 0, 1);  B = colormap(t)
//   R = B·(1 − α) + F·α  for a voxel of a structure with colour F and opacity α (R = B for l = 0)
//   the highlighted structure's R is converted to HSV and its value raised: V' = V + gain·(1 − V).
// Shading: kConstant draws each voxel as a flat block (nearest voxel); kSmooth interpolates the
// voxel colours bilinearly between voxel centres (clamped at the slice border).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "voxel/base/error.h"
#include "voxel/segmentation/segmentation.h"
#include "voxel/imaging/volume.h"

namespace jointsynth {

struct SliceAxes {
  int fixed = 0;  // index axis the plane fixes
  int u = 1;      // index axis along display columns
  int v = 2;      // index axis along display rows
  bool flip_v = true;  // row 0 is the *largest* index on axis v
};
/// Pre: plane != kVolume.
SliceAxes AxesOf(SlicePlane plane);
/// (columns, rows) of the plane's slices.
Eigen::Vector2i SliceSize(const ImageGeometry& geometry, SlicePlane plane);
/// Physical (width, height) in mm of one display pixel of the plane.
Eigen::Vector2d SlicePixel_mm(const ImageGeometry& geometry, SlicePlane plane);
/// Number of slices of the plane (the size of its fixed axis).
int SliceCount(const ImageGeometry& geometry, SlicePlane plane);
/// The voxel ijk at display column u, row v of slice `index`. Pre: all inside.
Eigen::Vector3i SliceToIndex(const ImageGeometry& geometry, SlicePlane plane, int index, int u, int v);

/// A colour map from t ∈ [0, 1] to RGB ∈ [0, 1]³.
struct ColorMap {
  enum class Kind { kRamp, kSpline };
  Kind kind = Kind::kRamp;
  // kRamp, per channel c: colour_c(t) = clamp(start_c + rate_c·t, 0, 1). Grey: start 0, rate 1.
  std::array<double, 3> start = {0.0, 0.0, 0.0};
  std::array<double, 3> rate = {1.0, 1.0, 1.0};
  // kSpline: ≥ 2 control points with strictly increasing t in [0, 1]; each channel is the monotone
  // cubic Hermite interpolant (Fritsch–Carlson) of its values, constant beyond the end points, and
  // clamped to [0, 1]. Monotone data give a monotone channel with no overshoot.
  struct ControlPoint {
    double t = 0.0;
    std::array<double, 3> rgb = {0.0, 0.0, 0.0};
  };
  std::vector<ControlPoint> points;
};
/// Pre: a valid map (ValidateColorMap).
std::array<double, 3> EvaluateColorMap(const ColorMap& map, double t);
Expected<bool> ValidateColorMap(const ColorMap& map);
/// A colour map from its command-line text (field "colormap" in errors):
///   "grey"                                    ramp: start 0, rate 1 on every channel
///   "hot"                                     ramp: starts (0, −1, −2), rates (3, 3, 3)
///   "ramp:sr,rr,sg,rg,sb,rb"                  start and rate per channel
///   "spline:t,r,g,b;t,r,g,b;..."              control points (≥ 2)
Expected<ColorMap> ParseColorMap(const std::string& text);

enum class Shading { kConstant, kSmooth };

/// A magnification region in display coordinates of the slice (voxel units, see the top):
/// [u0, u1] × [v0, v1], u0 < u1, v0 < v1.
struct SliceRegion {
  double u0 = 0, v0 = 0, u1 = 0, v1 = 0;
};

struct SliceRenderOptions {
  SlicePlane plane = SlicePlane::kAxial;
  int index = 0;                           // slice along the fixed axis
  ColorMap colormap;
  bool auto_window = true;                 // window = the volume's [min, max]
  double window_lo = 0.0, window_hi = 1.0; // used when !auto_window; lo < hi
  Shading shading = Shading::kConstant;
  std::vector<Structure> structures;       // colours and α per label; labels not listed are not drawn
  uint16_t highlight_label = 0;            // 0: none
  double highlight_gain = 0.5;             // in [0, 1]
  // Nested magnification stack: each region lies inside the one before (the first inside the
  // slice); the image shows the last one (the whole slice when empty).
  std::vector<SliceRegion> zoom_stack;
  int width_px = 512;  // output width; the height follows the region's physical aspect ratio
};

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // width·height·3, row-major from the top
  std::array<uint8_t, 3> at(int x, int y) const {
    const size_t o = 3 * (static_cast<size_t>(y) * width + x);
    return {rgb[o], rgb[o + 1], rgb[o + 2]};
  }
};

/// Intensity range [min, max] of the finite values (0, 0 when there are none).
std::array<double, 2> IntensityRange(const ScalarImage& image);

/// RGB ↔ HSV, all components in [0, 1] (h in turns).
std::array<double, 3> RgbToHsv(const std::array<double, 3>& rgb);
std::array<double, 3> HsvToRgb(const std::array<double, 3>& hsv);

/// Renders one slice. labels may be null (no blending); else the same dims as image. `range` is
/// the auto window (IntensityRange, computed once per volume by callers that render often).
/// Fails on a bad plane/index, colour map, window, zoom region or width (1 … 8192).
Expected<RgbImage> RenderSlice(const ScalarImage& image, const LabelImage* labels,
                               const SliceRenderOptions& options, std::array<double, 2> range);
Expected<RgbImage> RenderSlice(const ScalarImage& image, const LabelImage* labels,
                               const SliceRenderOptions& options);

/// PNG bytes of the image (8-bit RGB). compression_level 0 … 9.
std::vector<uint8_t> EncodePng(const RgbImage& image, int compression_level = 6);
/// Writes a PNG atomically (a temporary file in the same folder, then rename).
Expected<bool> WritePng(const std::string& path, const RgbImage& image);

}  // namespace jointsynth
