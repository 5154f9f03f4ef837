#include "voxel/contact/winkler_layer.h"

#include <algorithm>
#include <cmath>

#include "voxel/base/demand.h"

namespace jointsynth {

namespace {

// The units of a pass (bricks, or groups of candidates) go to a team's workers in this many runs per
// worker.
constexpr int64_t kRunsPerWorker = 8;

// One brick's share of the sums (added in brick order afterwards, whatever thread computed it).
struct Partial {
  WinklerResult r;
  // Its samples for the load solve's model, written at along_out[0 .. along_count) (the brick's own
  // stretch of a buffer with a place for every sample, so that no brick allocates); its candidates
  // for later passes (WinklerCandidates) likewise.
  LayerSampleAlong* along_out = nullptr;
  int32_t along_count = 0;
  int32_t* candidate_index_out = nullptr;
  double* candidate_floor_out = nullptr;
  int32_t candidate_count = 0;
  double bounded_gap_mm = std::numeric_limits<double>::infinity();  // min (bound − h) of the skipped
};

// Sample i at x (layer thickness h), its distance read: the smallest gap, the model, the sums.
// Returns s. The full pass and the pass over candidates share it, so their arithmetic is the same.
double ReadSample(const DistanceField& field, const SurfaceSamples& samples, const WinklerLayer& layer,
                  const WinklerQuery& q, int32_t i, const Eigen::Vector3d& x, double h, Partial& out) {
  WinklerResult& r = out.r;
  const Eigen::Vector3d& d = q.load_direction_F;
  const double reach_mm = std::max(0.0, q.along_reach_mm);
  // Where the Hessian is wanted whether or not the sample is in contact (the load solve's passes),
  // the one interpolation gives s too (bitwise Distance_mm's value).
  const bool same_hessian = q.want_second == (q.along != nullptr);
  DistanceSample f;
  double s0;
  if (same_hessian) {
    f = field.Evaluate(x, q.want_second);
    s0 = f.distance_mm;
  } else {
    s0 = field.Distance_mm(x);
  }
  r.min_gap_mm = std::min(r.min_gap_mm, s0 - h);
  if (s0 >= h + reach_mm) return s0;  // beyond: contributes nothing
  const bool in_contact = s0 < h;
  if (!same_hessian) f = field.Evaluate(x, in_contact ? q.want_second : q.along != nullptr);
  const double a = samples.areas_mm2()[i];
  if (f.distance_mm <= -field.band_inside_mm()) r.below_band = true;
  if (q.along && f.distance_mm < h + q.along_reach_mm)
    out.along_out[out.along_count++] = {a, h, f.distance_mm, f.gradient_F.dot(d), d.dot(f.hessian_F * d)};
  const double p = h - f.distance_mm;
  if (!in_contact || !(p > 0)) return s0;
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
  return s0;
}

// The full pass over one brick's samples [first, last), summed on the worker's stack and stored
// once (neighbouring bricks' partials share cache lines, and two workers write them at once).
void AccumulateBrick(const DistanceField& field, const SurfaceSamples& samples, const WinklerLayer& layer,
                     const WinklerQuery& q, int32_t first, int32_t last, Partial& stored) {
  Partial out = stored;
  const double reach_mm = std::max(0.0, q.along_reach_mm);
  const bool per_sample = samples.has_layer_thickness();
  const bool record = q.candidates != nullptr;
  const double record_below_mm = reach_mm + (record ? q.candidates->margin_mm : 0.0);  // s − h
  const auto keep = [&](int32_t i, double floor_mm) {
    if (!record || !(floor_mm < record_below_mm)) return;
    out.candidate_index_out[out.candidate_count] = i;
    out.candidate_floor_out[out.candidate_count++] = floor_mm;
  };
  for (int32_t i = first; i < last; ++i) {
    const Eigen::Vector3d x = q.X_FM * samples.points_G_mm()[i];
    const double h = per_sample ? samples.layer_thickness_mm()[i] : layer.thickness_mm;
    ++out.r.samples_visited;
    const double bound = field.DistanceLowerBound_mm(x);
    if (bound >= h + reach_mm) {  // s ≥ bound: beyond, contributes nothing
      out.bounded_gap_mm = std::min(out.bounded_gap_mm, bound - h);
      keep(i, bound - h);
      continue;
    }
    keep(i, ReadSample(field, samples, layer, q, i, x, h, out) - h);
  }
  stored = out;
}

// The pass over one brick's candidates [first, last) of q.candidates.
void AccumulateCandidates(const DistanceField& field, const SurfaceSamples& samples, const WinklerLayer& layer,
                          const WinklerQuery& q, int32_t first, int32_t last, Partial& stored) {
  Partial out = stored;
  const WinklerCandidates& c = *q.candidates;
  const double reach_mm = std::max(0.0, q.along_reach_mm);
  // How far a candidate's s − h may have fallen since it was recorded (L·t, the header).
  const double fall_mm = field.GradientBound() * q.candidates_travel_mm;
  const bool per_sample = samples.has_layer_thickness();
  for (int32_t k = first; k < last; ++k) {
    const int32_t i = c.index[static_cast<size_t>(k)];
    ++out.r.samples_visited;
    if (c.floor_mm[static_cast<size_t>(k)] - fall_mm >= reach_mm) continue;  // still beyond
    const Eigen::Vector3d x = q.X_FM * samples.points_G_mm()[i];
    const double h = per_sample ? samples.layer_thickness_mm()[i] : layer.thickness_mm;
    ReadSample(field, samples, layer, q, i, x, h, out);
  }
  stored = out;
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

// The smallest gap over the bricks `kept`, given the smallest over the interpolated samples: those
// whose bound is below it are interpolated, so that the minimum is exact.
double ExactMinGap(const DistanceField& field, const SurfaceSamples& samples, const WinklerLayer& layer,
                   const WinklerQuery& query, const std::vector<int32_t>& kept, double min_gap_mm) {
  const std::vector<int32_t>& first = samples.brick_first();
  const bool per_sample = samples.has_layer_thickness();
  for (const int32_t b : kept) {
    for (int32_t i = first[b]; i < first[b + 1]; ++i) {
      const Eigen::Vector3d x = query.X_FM * samples.points_G_mm()[i];
      const double h = per_sample ? samples.layer_thickness_mm()[i] : layer.thickness_mm;
      if (field.DistanceLowerBound_mm(x) - h < min_gap_mm) min_gap_mm = std::min(min_gap_mm, field.Distance_mm(x) - h);
    }
  }
  return min_gap_mm;
}

}  // namespace

WinklerResult EvaluateWinklerLayer(const DistanceField& field, const SurfaceSamples& samples,
                                   const WinklerLayer& layer, const WinklerQuery& query) {
  JOINTSYNTH_DEMAND(layer.thickness_mm > 0 && layer.onset_mm >= 0 && layer.onset_mm < layer.thickness_mm);
  const std::vector<int32_t>& first = samples.brick_first();
  const int64_t bricks = static_cast<int64_t>(first.size()) - 1;
  const std::vector<uint8_t>* mask = query.moving_brick_mask;
  JOINTSYNTH_DEMAND(!mask || mask->empty() || static_cast<int64_t>(mask->size()) == bricks);
  const auto visits = [&](int32_t b) { return !mask || mask->empty() || (*mask)[b]; };
  WinklerCandidates* const candidates = query.candidates;
  const bool restricted = candidates && query.candidates_travel_mm >= 0;
  if (restricted)
    JOINTSYNTH_DEMAND(2 * field.GradientBound() * query.candidates_travel_mm <= candidates->margin_mm);
  // The units of work: the bricks (a full pass) or the groups of candidates (a restricted one) that
  // the mask keeps, in brick order.
  std::vector<int32_t> kept;
  if (restricted) {
    kept.reserve(candidates->group_brick.size());
    for (int32_t g = 0; g < static_cast<int32_t>(candidates->group_brick.size()); ++g)
      if (visits(candidates->group_brick[static_cast<size_t>(g)])) kept.push_back(g);
  } else {
    kept.reserve(static_cast<size_t>(bricks));
    for (int32_t b = 0; b < bricks; ++b)
      if (visits(b) && first[b + 1] > first[b]) kept.push_back(b);
  }
  const auto brick_of = [&](size_t k) { return restricted ? candidates->group_brick[static_cast<size_t>(kept[k])] : kept[k]; };
  std::vector<Partial> parts(kept.size());
  // One place per sample for the model's samples and for the candidates, kept by the calling thread
  // between calls.
  static thread_local std::vector<LayerSampleAlong> along_buffer;
  static thread_local std::vector<int32_t> candidate_index_buffer;
  static thread_local std::vector<double> candidate_floor_buffer;
  const size_t sample_count = samples.points_G_mm().size();
  if (query.along) {
    if (along_buffer.size() < sample_count) along_buffer.resize(sample_count);
    for (size_t k = 0; k < kept.size(); ++k) parts[k].along_out = along_buffer.data() + first[brick_of(k)];
  }
  if (candidates && !restricted) {
    if (candidate_index_buffer.size() < sample_count) {
      candidate_index_buffer.resize(sample_count);
      candidate_floor_buffer.resize(sample_count);
    }
    for (size_t k = 0; k < kept.size(); ++k) {
      parts[k].candidate_index_out = candidate_index_buffer.data() + first[kept[k]];
      parts[k].candidate_floor_out = candidate_floor_buffer.data() + first[kept[k]];
    }
  }
  const auto one = [&](int64_t k) {
    const size_t kk = static_cast<size_t>(k);
    if (restricted) {
      const int32_t g = kept[kk];
      AccumulateCandidates(field, samples, layer, query, candidates->group_first[static_cast<size_t>(g)],
                           candidates->group_first[static_cast<size_t>(g) + 1], parts[kk]);
    } else {
      const int32_t b = kept[kk];
      AccumulateBrick(field, samples, layer, query, first[b], first[b + 1], parts[kk]);
    }
  };
  if (query.team) {
    // Runs of consecutive units, a few per worker: one claim per run rather than per brick (most
    // bricks take a few hundred ns, a claim on the shared counter about as long).
    const int64_t units = static_cast<int64_t>(kept.size());
    const int64_t runs = std::min<int64_t>(units, kRunsPerWorker * query.team->size());
    query.team->Run(runs, [&](int64_t r) {
      for (int64_t k = units * r / runs; k < units * (r + 1) / runs; ++k) one(k);
    });
  } else {
    for (int64_t k = 0; k < static_cast<int64_t>(kept.size()); ++k) one(k);
  }
  WinklerResult sum;
  double bounded_gap_mm = std::numeric_limits<double>::infinity();
  if (query.along) query.along->clear();
  if (candidates && !restricted) {
    candidates->index.clear();
    candidates->floor_mm.clear();
    candidates->group_brick.clear();
    candidates->group_first.assign(1, 0);
  }
  for (size_t k = 0; k < parts.size(); ++k) {
    const Partial& part = parts[k];
    Add(sum, part.r);
    bounded_gap_mm = std::min(bounded_gap_mm, part.bounded_gap_mm);
    if (query.along) query.along->insert(query.along->end(), part.along_out, part.along_out + part.along_count);
    if (candidates && !restricted && part.candidate_count > 0) {
      candidates->index.insert(candidates->index.end(), part.candidate_index_out,
                               part.candidate_index_out + part.candidate_count);
      candidates->floor_mm.insert(candidates->floor_mm.end(), part.candidate_floor_out,
                                  part.candidate_floor_out + part.candidate_count);
      candidates->group_brick.push_back(kept[k]);
      candidates->group_first.push_back(static_cast<int32_t>(candidates->index.size()));
    }
  }
  // The smallest gap may lie among the skipped samples (only when none came near the layer). (A
  // restricted pass's smallest gap is only used when it is below along_reach_mm, where this never
  // applies.)
  if (!restricted && bounded_gap_mm < sum.min_gap_mm) sum.min_gap_mm = ExactMinGap(field, samples, layer, query, kept, sum.min_gap_mm);
  sum.load_mm3 = -sum.force_F_mm3.dot(query.load_direction_F);
  return sum;
}

}  // namespace jointsynth
