#include "voxel/contact/winkler_layer.h"

#include <algorithm>
#include <cmath>

#include "voxel/base/demand.h"

namespace jointsynth {

namespace {

// One brick's share of the sums (added in brick order afterwards, whatever thread computed it).
struct Partial {
  WinklerResult r;
  // Its samples for the load solve's model, written at along_out[0 .. along_count) (the brick's own
  // stretch of a buffer with a place for every sample, so that no brick allocates).
  LayerSampleAlong* along_out = nullptr;
  int32_t along_count = 0;
  double bounded_gap_mm = std::numeric_limits<double>::infinity();  // min (bound − h) of the skipped
};

void AccumulateBrick(const DistanceField& field, const SurfaceSamples& samples, const WinklerLayer& layer,
                     const WinklerQuery& q, int32_t first, int32_t last, Partial& out) {
  WinklerResult& r = out.r;
  const Eigen::Vector3d& d = q.load_direction_F;
  const double reach_mm = std::max(0.0, q.along_reach_mm);
  const double inside_mm = -field.band_inside_mm();
  const bool per_sample = samples.has_layer_thickness();
  const bool same_hessian = q.want_second == (q.along != nullptr);
  for (int32_t i = first; i < last; ++i) {
    const Eigen::Vector3d x = q.X_FM * samples.points_G_mm()[i];
    const double h = per_sample ? samples.layer_thickness_mm()[i] : layer.thickness_mm;
    ++r.samples_visited;
    const double bound = field.DistanceLowerBound_mm(x);
    if (bound >= h + reach_mm) {  // s ≥ bound: beyond, contributes nothing
      out.bounded_gap_mm = std::min(out.bounded_gap_mm, bound - h);
      continue;
    }
    // Where the Hessian is wanted whether or not the sample is in contact (the load solve's passes),
    // the one interpolation gives s too (bitwise Distance_mm's value).
    DistanceSample f;
    double s0;
    if (same_hessian) {
      f = field.Evaluate(x, q.want_second);
      s0 = f.distance_mm;
    } else {
      s0 = field.Distance_mm(x);
    }
    r.min_gap_mm = std::min(r.min_gap_mm, s0 - h);
    if (s0 >= h + reach_mm) continue;  // beyond: contributes nothing
    const bool in_contact = s0 < h;
    if (!same_hessian) f = field.Evaluate(x, in_contact ? q.want_second : q.along != nullptr);
    const double a = samples.areas_mm2()[i];
    if (f.distance_mm <= inside_mm) r.below_band = true;
    if (q.along && f.distance_mm < h + q.along_reach_mm)
      out.along_out[out.along_count++] = {a, h, f.distance_mm, f.gradient_F.dot(d), d.dot(f.hessian_F * d)};
    const double p = h - f.distance_mm;
    if (!in_contact || !(p > 0)) continue;
    const double pressure = layer.Pressure(p);
    ++r.samples_in_contact;
    const Eigen::Vector3d arm = x - q.origin_F_mm;
    const Eigen::Vector3d push = (a * pressure) * f.gradient_F;
    r.energy_mm4 += a * layer.Energy(p);
    r.force_F_mm3 += push;
    r.moment_F_mm4 += arm.cross(push);
    r.contact_area_mm2 += a;
    r.penetration_area_mm3 += a * p;
    r.peak_penetration_mm = std::max(r.peak_penetration_mm, p);
    if (q.want_second) {
      const double gd = f.gradient_F.dot(d);
      const Eigen::Vector3d v = a * (layer.Stiffness(p) * gd * f.gradient_F - pressure * (f.hessian_F * d));
      r.load_slope_mm2 += v.dot(d);
      r.load_slope_force_F_mm2 += v;
      r.load_slope_moment_F_mm3 += arm.cross(v);
    }
  }
}

void Add(WinklerResult& sum, const WinklerResult& r) {
  sum.energy_mm4 += r.energy_mm4;
  sum.force_F_mm3 += r.force_F_mm3;
  sum.moment_F_mm4 += r.moment_F_mm4;
  sum.load_slope_mm2 += r.load_slope_mm2;
  sum.load_slope_force_F_mm2 += r.load_slope_force_F_mm2;
  sum.load_slope_moment_F_mm3 += r.load_slope_moment_F_mm3;
  sum.contact_area_mm2 += r.contact_area_mm2;
  sum.penetration_area_mm3 += r.penetration_area_mm3;
  sum.peak_penetration_mm = std::max(sum.peak_penetration_mm, r.peak_penetration_mm);
  sum.min_gap_mm = std::min(sum.min_gap_mm, r.min_gap_mm);
  sum.samples_visited += r.samples_visited;
  sum.samples_in_contact += r.samples_in_contact;
  sum.below_band = sum.below_band || r.below_band;
}

}  // namespace

WinklerResult EvaluateWinklerLayer(const DistanceField& field, const SurfaceSamples& samples,
                                   const WinklerLayer& layer, const WinklerQuery& query) {
  JOINTSYNTH_DEMAND(layer.thickness_mm > 0 && layer.onset_mm >= 0 && layer.onset_mm < layer.thickness_mm);
  const std::vector<int32_t>& first = samples.brick_first();
  const int64_t bricks = static_cast<int64_t>(first.size()) - 1;
  const std::vector<uint8_t>* mask = query.moving_brick_mask;
  JOINTSYNTH_DEMAND(!mask || mask->empty() || static_cast<int64_t>(mask->size()) == bricks);
  std::vector<int32_t> kept;
  kept.reserve(static_cast<size_t>(bricks));
  for (int32_t b = 0; b < bricks; ++b)
    if ((!mask || mask->empty() || (*mask)[b]) && first[b + 1] > first[b]) kept.push_back(b);
  std::vector<Partial> parts(kept.size());
  // One place per sample for the model's samples, kept by the calling thread between calls.
  static thread_local std::vector<LayerSampleAlong> along_buffer;
  if (query.along) {
    if (along_buffer.size() < samples.points_G_mm().size()) along_buffer.resize(samples.points_G_mm().size());
    for (size_t k = 0; k < kept.size(); ++k) parts[k].along_out = along_buffer.data() + first[kept[k]];
  }
  const auto one = [&](int64_t k) {
    const int32_t b = kept[static_cast<size_t>(k)];
    AccumulateBrick(field, samples, layer, query, first[b], first[b + 1], parts[static_cast<size_t>(k)]);
  };
  if (query.team) {
    query.team->Run(static_cast<int64_t>(kept.size()), one);
  } else {
    for (int64_t k = 0; k < static_cast<int64_t>(kept.size()); ++k) one(k);
  }
  WinklerResult sum;
  double bounded_gap_mm = std::numeric_limits<double>::infinity();
  if (query.along) query.along->clear();
  for (const Partial& part : parts) {
    Add(sum, part.r);
    bounded_gap_mm = std::min(bounded_gap_mm, part.bounded_gap_mm);
    if (query.along) query.along->insert(query.along->end(), part.along_out, part.along_out + part.along_count);
  }
  // The smallest gap may lie among the skipped samples (only when none came near the layer): those
  // whose bound is below the gap found are interpolated, so that the minimum is exact.
  if (bounded_gap_mm < sum.min_gap_mm) {
    const bool per_sample = samples.has_layer_thickness();
    for (const int32_t b : kept) {
      for (int32_t i = first[b]; i < first[b + 1]; ++i) {
        const Eigen::Vector3d x = query.X_FM * samples.points_G_mm()[i];
        const double h = per_sample ? samples.layer_thickness_mm()[i] : layer.thickness_mm;
        if (field.DistanceLowerBound_mm(x) - h < sum.min_gap_mm)
          sum.min_gap_mm = std::min(sum.min_gap_mm, field.Distance_mm(x) - h);
      }
    }
  }
  sum.load_mm3 = -sum.force_F_mm3.dot(query.load_direction_F);
  return sum;
}

}  // namespace jointsynth
