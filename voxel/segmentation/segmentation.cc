#include "voxel/segmentation/segmentation.h"
#include "voxel/support/format.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace jointsynth {
namespace {

constexpr std::string_view kPlaneNames[] = {"sagittal", "coronal", "axial", "3d"};
constexpr std::string_view kToolNames[] = {"paint", "grow", "grow_distance", "grow_threshold"};
constexpr std::string_view kStatisticsNames[] = {"marked", "window"};

template <class E, size_t N>
bool ParseName(std::string_view name, const std::string_view (&names)[N], E* out) {
  for (size_t n = 0; n < N; ++n) {
    if (names[n] == name) {
      *out = static_cast<E>(n);
      return true;
    }
  }
  return false;
}

Error OpError(std::string field, std::string message) {
  return Error{"", 0, std::move(field), std::move(message)};
}

// An index box [lo, hi] (both ends included) that the tools work in: the slice (lo = hi on the fixed
// axis) or the volume, cut down to the ball's bounding box when a distance limit applies.
struct Box {
  Eigen::Vector3i lo, hi;
  Eigen::Vector3i Size() const { return hi - lo + Eigen::Vector3i::Ones(); }
  int64_t Count() const {
    const Eigen::Vector3i n = Size();
    return static_cast<int64_t>(n.x()) * n.y() * n.z();
  }
};

Box WorkBox(const ImageGeometry& g, const SegmentationOp& op, bool limit_to_ball) {
  Box box{Eigen::Vector3i::Zero(), g.dims - Eigen::Vector3i::Ones()};
  const int fixed = FixedAxis(op.plane);
  if (fixed >= 0) box.lo[fixed] = box.hi[fixed] = op.seed_ijk[fixed];
  if (limit_to_ball) {
    for (int a = 0; a < 3; ++a) {
      if (a == fixed) continue;
      // Voxels farther than radius along one axis are outside the ball; +1 absorbs round-off.
      const int reach = static_cast<int>(std::floor(op.radius_mm / g.spacing_mm[a])) + 1;
      box.lo[a] = std::max(box.lo[a], op.seed_ijk[a] - reach);
      box.hi[a] = std::min(box.hi[a], op.seed_ijk[a] + reach);
    }
  }
  return box;
}

// ‖diag(spacing)·(ijk − seed)‖ ≤ r, with a relative tolerance of 1e-9 so that voxels exactly on the
// sphere (e.g. r = 2 voxels) are in, whatever the spacing's binary representation.
struct BallTest {
  Eigen::Vector3d spacing_mm;
  Eigen::Vector3i seed;
  double r2_mm2;
  bool Inside(int i, int j, int k) const {
    const double dx = (i - seed.x()) * spacing_mm.x();
    const double dy = (j - seed.y()) * spacing_mm.y();
    const double dz = (k - seed.z()) * spacing_mm.z();
    return dx * dx + dy * dy + dz * dz <= r2_mm2;
  }
};

BallTest MakeBall(const ImageGeometry& g, const SegmentationOp& op) {
  return BallTest{g.spacing_mm, op.seed_ijk, op.radius_mm * op.radius_mm * (1.0 + 1e-9)};
}

// μ and σ (population) of the values selected by `take`, over box.
template <class Take>
void MeanSigma(const ScalarImage& image, const Box& box, Take take, int64_t* count, double* mean,
               double* sigma) {
  // Two passes (mean, then squared deviations) for accuracy; the values are floats.
  const ImageGeometry& g = image.geometry;
  double sum = 0.0;
  int64_t n = 0;
  for (int k = box.lo.z(); k <= box.hi.z(); ++k)
    for (int j = box.lo.y(); j <= box.hi.y(); ++j) {
      const int64_t row = g.LinearIndex(0, j, k);
      for (int i = box.lo.x(); i <= box.hi.x(); ++i)
        if (take(row + i)) {
          sum += image.data[row + i];
          ++n;
        }
    }
  *count = n;
  if (n == 0) return;
  const double mu = sum / static_cast<double>(n);
  double ss = 0.0;
  for (int k = box.lo.z(); k <= box.hi.z(); ++k)
    for (int j = box.lo.y(); j <= box.hi.y(); ++j) {
      const int64_t row = g.LinearIndex(0, j, k);
      for (int i = box.lo.x(); i <= box.hi.x(); ++i)
        if (take(row + i)) {
          const double d = image.data[row + i] - mu;
          ss += d * d;
        }
    }
  *mean = mu;
  *sigma = std::sqrt(ss / static_cast<double>(n));
}

}  // namespace

std::string_view ToString(SlicePlane plane) { return kPlaneNames[static_cast<int>(plane)]; }
std::string_view ToString(SegTool tool) { return kToolNames[static_cast<int>(tool)]; }
std::string_view ToString(GrowStatistics s) { return kStatisticsNames[static_cast<int>(s)]; }
bool ParseSlicePlane(std::string_view name, SlicePlane* plane) {
  return ParseName(name, kPlaneNames, plane);
}
bool ParseSegTool(std::string_view name, SegTool* tool) { return ParseName(name, kToolNames, tool); }
bool ParseGrowStatistics(std::string_view name, GrowStatistics* statistics) {
  return ParseName(name, kStatisticsNames, statistics);
}

int FixedAxis(SlicePlane plane) {
  switch (plane) {
    case SlicePlane::kSagittal: return 0;
    case SlicePlane::kCoronal: return 1;
    case SlicePlane::kAxial: return 2;
    case SlicePlane::kVolume: return -1;
  }
  return -1;
}

std::vector<Structure> DefaultStructures() {
  return {
      {1, "calcaneus bone", {0.90, 0.80, 0.55}, 0.5},
      {2, "calcaneus cartilage", {0.20, 0.60, 1.00}, 0.5},
      {3, "talus bone", {0.95, 0.35, 0.25}, 0.5},
      {4, "talus cartilage", {0.30, 0.90, 0.30}, 0.5},
      {5, "fluid", {0.80, 0.30, 0.90}, 0.5},
  };
}

Expected<bool> ValidateSegmentationOp(const ScalarImage& image, const LabelImage& labels,
                                      const SegmentationOp& op) {
  const ImageGeometry& g = image.geometry;
  if (labels.geometry.dims != g.dims || static_cast<int64_t>(labels.data.size()) != g.size() ||
      static_cast<int64_t>(image.data.size()) != g.size())
    return OpError("labels", "label map and image differ in size");
  for (int a = 0; a < 3; ++a) {
    if (op.seed_ijk[a] < 0 || op.seed_ijk[a] >= g.dims[a])
      return OpError("seed", "index " + std::to_string(op.seed_ijk[a]) + " on axis " +
                                 std::to_string(a) + " is outside [0, " +
                                 std::to_string(g.dims[a] - 1) + "]");
  }
  if (op.label == 0) return OpError("structure", "label 0 is the background, expected ≥ 1");
  const bool uses_radius = op.tool == SegTool::kPaint || op.tool == SegTool::kGrowDistance;
  if (uses_radius && !(std::isfinite(op.radius_mm) && op.radius_mm > 0.0))
    return OpError("radius_mm", "expected a finite number > 0, got " + FormatDouble(op.radius_mm));
  if (op.tool == SegTool::kGrow || op.tool == SegTool::kGrowDistance) {
    if (!(std::isfinite(op.deviation) && op.deviation >= 0.0))
      return OpError("deviation", "expected a finite number ≥ 0, got " + FormatDouble(op.deviation));
    if (op.statistics == GrowStatistics::kWindow && (op.window_vox < 0 || op.window_vox > 1000))
      return OpError("window", "expected 0 … 1000 voxels, got " + std::to_string(op.window_vox));
  }
  if (op.tool == SegTool::kGrowThreshold &&
      !(std::isfinite(op.lower) && std::isfinite(op.upper) && op.lower <= op.upper))
    return OpError("lower", "expected finite lower ≤ upper, got " + FormatDouble(op.lower) + " and " +
                                FormatDouble(op.upper));
  return true;
}

namespace {

/// The region-growing tools' interval [lo, hi] = mean ± deviation·σ of the marked structure or of the
/// window around the seed (the mean and σ into `st`).
Expected<bool> GrowInterval(const ScalarImage& image, const LabelImage& labels, const SegmentationOp& op,
                            SegmentationResult& st, double& lo, double& hi) {
  const ImageGeometry& g = image.geometry;
  const uint16_t L = op.label;
  int64_t n = 0;
  double mean = 0.0, sigma = 0.0;
  if (op.statistics == GrowStatistics::kMarked) {
    const Box all{Eigen::Vector3i::Zero(), g.dims - Eigen::Vector3i::Ones()};
    MeanSigma(image, all, [&](int64_t v) { return labels.data[v] == L; }, &n, &mean, &sigma);
    if (n == 0)
      return OpError("statistics", "structure " + std::to_string(L) +
                                       " has no marked voxels yet; use statistics = \"window\"");
  } else {
    Box win = WorkBox(g, op, false);
    for (int a = 0; a < 3; ++a) {
      if (a == FixedAxis(op.plane)) continue;
      win.lo[a] = std::max(0, op.seed_ijk[a] - op.window_vox);
      win.hi[a] = std::min(g.dims[a] - 1, op.seed_ijk[a] + op.window_vox);
    }
    MeanSigma(image, win, [](int64_t) { return true; }, &n, &mean, &sigma);
  }
  st.mean = mean;
  st.sigma = sigma;
  lo = mean - op.deviation * sigma;
  hi = mean + op.deviation * sigma;
  return true;
}

/// The voxels of `box` connected to the seed through voxels that `accept` (and, when `limited`, lie
/// in the ball), sorted by linear index; the seed is accepted.
template <class Accept>
std::vector<int64_t> FloodFill(const ImageGeometry& g, const Box& box, const SegmentationOp& op, bool limited,
                               const BallTest& ball, const Accept& accept) {
  // Scanline flood fill over the box with an explicit stack of spans (no recursion). Spans run
  // along the first axis of the box with more than one voxel; a span's neighbours are the rows
  // ±1 along the other two axes (a slice box has size 1 on its fixed axis, where those rows fall
  // outside), which is 4-connectivity in a slice and 6-connectivity in 3D.
  // state: 0 unseen, 1 in the region, 2 rejected.
  const Eigen::Vector3i n = box.Size();
  std::vector<uint8_t> state(static_cast<size_t>(box.Count()), 0);
  const int64_t local_stride[3] = {1, n.x(), static_cast<int64_t>(n.x()) * n.y()};
  const int64_t global_stride[3] = {1, g.dims.x(), static_cast<int64_t>(g.dims.x()) * g.dims.y()};
  int span_axis = 0;
  while (span_axis < 2 && n[span_axis] == 1) ++span_axis;
  const int other[2] = {span_axis == 0 ? 1 : 0, span_axis == 2 ? 1 : 2};
  const auto local_of = [&](const int p[3]) {
    return (p[0] - box.lo.x()) * local_stride[0] + (p[1] - box.lo.y()) * local_stride[1] +
           (p[2] - box.lo.z()) * local_stride[2];
  };
  const auto global_of = [&](const int p[3]) {
    return p[0] * global_stride[0] + p[1] * global_stride[1] + p[2] * global_stride[2];
  };
  // Tests voxel p once (unseen → in or rejected); true when it joins the region now.
  int64_t count = 1;  // the seed
  const auto take = [&](const int p[3]) {
    uint8_t& st_p = state[local_of(p)];
    if (st_p != 0) return false;
    const bool in = accept(global_of(p)) && (!limited || ball.Inside(p[0], p[1], p[2]));
    st_p = in ? 1 : 2;
    count += in;
    return in;
  };
  struct Span {
    int first, last;  // along span_axis, inclusive
    int c[3];    // the other coordinates (c[span_axis] unused)
  };
  std::vector<Span> stack;
  // Grows a span from p (already taken) in both directions and pushes it.
  const auto push_span = [&](int p[3]) {
    const int at = p[span_axis];
    int first = at, last = at;
    for (int q = at - 1; q >= box.lo[span_axis]; --q) {
      p[span_axis] = q;
      if (!take(p)) break;
      first = q;
    }
    for (int q = at + 1; q <= box.hi[span_axis]; ++q) {
      p[span_axis] = q;
      if (!take(p)) break;
      last = q;
    }
    p[span_axis] = at;
    stack.push_back(Span{first, last, {p[0], p[1], p[2]}});
  };
  {
    int p[3] = {op.seed_ijk.x(), op.seed_ijk.y(), op.seed_ijk.z()};
    state[local_of(p)] = 1;
    push_span(p);
  }
  while (!stack.empty()) {
    const Span span = stack.back();
    stack.pop_back();
    for (int o = 0; o < 2; ++o) {
      const int axis = other[o];
      for (int step : {-1, 1}) {
        int p[3] = {span.c[0], span.c[1], span.c[2]};
        p[axis] += step;
        if (p[axis] < box.lo[axis] || p[axis] > box.hi[axis]) continue;
        for (int q = span.first; q <= span.last; ++q) {
          p[span_axis] = q;
          if (!take(p)) continue;
          push_span(p);
          // Everything up to the pushed span's end is now seen; continue after it.
          q = stack.back().last;
        }
      }
    }
  }
  // Scanning the box in memory order gives the region sorted by linear index.
  std::vector<int64_t> region;
  region.reserve(static_cast<size_t>(count));
  for (int k = box.lo.z(); k <= box.hi.z(); ++k)
    for (int j = box.lo.y(); j <= box.hi.y(); ++j) {
      const int64_t row_local = (j - box.lo.y()) * local_stride[1] + (k - box.lo.z()) * local_stride[2];
      const int64_t row = g.LinearIndex(box.lo.x(), j, k);
      for (int64_t d = 0; d < n.x(); ++d)
        if (state[row_local + d] == 1) region.push_back(row + d);
    }
  return region;
}

}  // namespace

Expected<std::vector<int64_t>> SelectRegion(const ScalarImage& image, const LabelImage& labels,
                                            const SegmentationOp& op, SegmentationResult* stats) {
  if (Expected<bool> valid = ValidateSegmentationOp(image, labels, op); !valid) return valid.error();
  const ImageGeometry& g = image.geometry;
  const uint16_t L = op.label;
  const bool limited = op.tool == SegTool::kPaint || op.tool == SegTool::kGrowDistance;
  const Box box = WorkBox(g, op, limited);
  const BallTest ball = MakeBall(g, op);
  SegmentationResult local;
  SegmentationResult& st = stats ? *stats : local;
  st.mean = st.sigma = st.lower = st.upper = 0.0;

  // Another structure is a wall unless overwrite is set.
  const auto wall = [&](int64_t v) {
    const uint16_t l = labels.data[v];
    return !op.overwrite && l != 0 && l != L;
  };

  std::vector<int64_t> region;
  if (op.tool == SegTool::kPaint) {
    for (int k = box.lo.z(); k <= box.hi.z(); ++k)
      for (int j = box.lo.y(); j <= box.hi.y(); ++j)
        for (int i = box.lo.x(); i <= box.hi.x(); ++i)
          if (ball.Inside(i, j, k)) region.push_back(g.LinearIndex(i, j, k));
    return region;
  }

  // The acceptance interval [lo, hi] on intensity.
  double lo = op.lower, hi = op.upper;
  if (op.tool == SegTool::kGrow || op.tool == SegTool::kGrowDistance) {
    if (Expected<bool> ok = GrowInterval(image, labels, op, st, lo, hi); !ok) return ok.error();
  }
  st.lower = lo;
  st.upper = hi;

  const auto accept = [&](int64_t v) {
    const double x = image.data[v];  // NaN fails both comparisons
    return x >= lo && x <= hi && !wall(v);
  };
  const int64_t seed_v = g.LinearIndex(op.seed_ijk.x(), op.seed_ijk.y(), op.seed_ijk.z());
  if (!accept(seed_v)) return region;
  return FloodFill(g, box, op, limited, ball, accept);
}

Expected<SegmentationResult> ApplySegmentation(const ScalarImage& image, LabelImage& labels,
                                               const SegmentationOp& op) {
  SegmentationResult result;
  Expected<std::vector<int64_t>> region = SelectRegion(image, labels, op, &result);
  if (!region) return region.error();
  const uint16_t L = op.label;
  const int64_t seed_v =
      image.geometry.LinearIndex(op.seed_ijk.x(), op.seed_ijk.y(), op.seed_ijk.z());
  result.unmarked = labels.data[seed_v] == L;
  result.region_voxels = static_cast<int64_t>(region->size());
  result.changes.reserve(region->size());
  for (const int64_t v : *region) {
    uint16_t& l = labels.data[v];
    uint16_t after = l;
    if (result.unmarked) {
      if (l == L) after = 0;
    } else if (l == 0 || (op.overwrite && l != L)) {
      after = L;
    }
    if (after != l) {
      result.changes.push_back({v, l});
      l = after;
    }
  }
  result.changed_voxels = static_cast<int64_t>(result.changes.size());
  return result;
}

double DiceCoefficient(const LabelImage& a, uint16_t label_a, const LabelImage& b, uint16_t label_b) {
  JOINTSYNTH_DEMAND(a.data.size() == b.data.size());
  int64_t na = 0, nb = 0, both = 0;
  for (size_t v = 0; v < a.data.size(); ++v) {
    const bool in_a = a.data[v] == label_a, in_b = b.data[v] == label_b;
    na += in_a;
    nb += in_b;
    both += in_a && in_b;
  }
  if (na + nb == 0) return 1.0;
  return 2.0 * static_cast<double>(both) / static_cast<double>(na + nb);
}

}  // namespace jointsynth
