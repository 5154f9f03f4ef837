#include "sim/validation/phantom_validation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "sim/run/run_files.h"
#include "sim/run/method_comparison.h"
#include "sim/search/path_search.h"
#include "sim/scene/scene.h"
#include "sim/scene/scene_file.h"
#include "voxel/support/atomic_file.h"
#include "voxel/base/demand.h"

namespace jointsynth {

std::vector<PhantomCase> DefaultPhantomCases() {
  return {{ScrewKind::kBarrel, 42, 16}, {ScrewKind::kBarrel, 25, 5},  {ScrewKind::kBarrel, 60, 30},
          {ScrewKind::kTorus, 42, 16},  {ScrewKind::kTorus, 30, 25},  {ScrewKind::kTorus, 55, 10}};
}

namespace {

// The phantom's scene file loaded as if its `method` key said `method`.
Expected<Scene> LoadWithMethod(const std::filesystem::path& scene_file, Method method) {
  SceneLoadOptions load;
  load.method = method;
  return LoadScene(scene_file, load);
}

}  // namespace

// The header says why the ideal form keeps the true path congruent.
Expected<Scene> LoadPhantomAsCongruence(const std::filesystem::path& scene_file, int threads,
                                       std::optional<double> uniform_mm) {
  SceneLoadOptions load;
  load.method = Method::kRobust;
  Expected<SceneSpec> spec = LoadSceneFile(scene_file, load);
  if (!spec.ok()) return spec.error();
  spec->motion.criterion = Criterion::kCongruence;
  spec->congruence = CongruenceSpec{};
  spec->load = LoadSpec{};
  if (uniform_mm) {
    spec->congruence.layer = CongruenceSpec::Layer::kUniform;
    spec->congruence.cartilage_mm = *uniform_mm;
    spec->congruence.onset_mm = std::min(spec->congruence.onset_mm, 0.4 * *uniform_mm);
    spec->load.lateral_stiffness = 0.0;
  }
  return BuildScene(*std::move(spec), threads);
}

namespace {

// Which criterion RunMethod runs: the scene's own (Hamilton's), or the congruence criterion at its
// defaults or in its ideal form for the phantom (LoadPhantomAsCongruence).
struct CriterionChoice {
  bool congruence = false;
  std::optional<double> uniform_mm;
};

Expected<PhantomMethodResult> RunMethod(const std::filesystem::path& scene_file, Method method,
                                        const Eigen::Vector3d& true_axis, const std::filesystem::path& run_dir,
                                        int threads, const std::function<bool()>& stop, CriterionChoice criterion = {}) {
  Expected<Scene> scene = criterion.congruence ? LoadPhantomAsCongruence(scene_file, threads, criterion.uniform_mm)
                                               : LoadWithMethod(scene_file, method);
  if (!scene.ok()) return scene.error();
  Expected<MethodRun> run = RunMethodToFolder(*scene, run_dir, threads, /*cull=*/true, {}, stop);
  if (!run.ok()) return run.error();
  PhantomMethodResult r;
  r.seconds = run->seconds;
  r.steps = static_cast<int>(run->steps.size());
  r.feasible_steps = run->feasible_steps;
  r.evaluations_per_step = run->evaluations_per_step;
  r.seconds_per_step = run->seconds_per_step;
  const AxisFit& axis = run->axis;
  r.axis_valid = axis.valid;
  if (axis.valid) {
    const double c = std::min(1.0, std::abs(axis.direction_W.normalized().dot(true_axis.normalized())));
    r.axis_error_deg = std::acos(c) * 180 / M_PI;
    r.inclination_deg = axis.inclination_deg;
    r.deviation_deg = axis.deviation_deg;
    r.dispersion_deg = axis.dispersion_deg;
  }
  return r;
}

}  // namespace

Expected<TruePathProfile> MeasureTruePath(const ScrewPhantom& phantom, const std::filesystem::path& scene_file,
                                          Method method, double by_deg, int threads) {
  JOINTSYNTH_DEMAND(by_deg > 0);
  Expected<Scene> scene = LoadWithMethod(scene_file, method);
  if (!scene.ok()) return scene.error();
  const ContactModel model(*scene, threads);
  TruePathProfile profile;
  const double from = phantom.options.roll_from_deg, to = phantom.options.roll_to_deg;
  // Samples at integer multiples of by_deg, so that roll 0 is one of them.
  for (long k = std::lround(std::ceil(from / by_deg - 1e-9)); k * by_deg <= to + 1e-9; ++k)
    profile.roll_deg.push_back(k * by_deg);
  std::vector<PoseVector> poses;
  for (double roll : profile.roll_deg) {
    PoseVector pose = TruePoseForRoll(phantom.axis_direction_W, phantom.axis_point_W_mm, phantom.origin_W_mm,
                                      roll * M_PI / 180);
    poses.push_back(pose);
  }
  EvaluatorPool pool(model, threads);
  profile.measures = pool.Evaluate(poses);
  const size_t n = profile.measures.size();
  double lo = HUGE_VAL, hi = -HUGE_VAL, sum = 0;
  for (size_t k = 0; k < n; ++k) {
    const PoseMeasures& m = profile.measures[k];
    if (!m.feasible) {
      profile.max_step_variation = profile.spread = profile.aligned_ratio = HUGE_VAL;
      return profile;
    }
    lo = std::min(lo, m.f);
    hi = std::max(hi, m.f);
    sum += m.f;
    if (k > 0) {
      const double a = profile.measures[k - 1].f, b = m.f;
      const double variation = std::min(a, b) > 0 ? std::abs(b - a) / std::min(a, b) : (a == b ? 0 : HUGE_VAL);
      profile.max_step_variation = std::max(profile.max_step_variation, variation);
    }
  }
  profile.spread = sum > 0 ? (hi - lo) / (sum / n) : (hi > lo ? HUGE_VAL : 0);
  for (size_t k = 0; k < n; ++k)
    if (std::abs(profile.roll_deg[k]) < 1e-9 && k > 0 && k + 1 < n)
    {
      const double neighbours = std::max(profile.measures[k - 1].f, profile.measures[k + 1].f);
      profile.aligned_ratio = neighbours > 0 ? profile.measures[k].f / neighbours
                                             : (profile.measures[k].f > 0 ? HUGE_VAL : 1.0);
    }
  return profile;
}

std::string TruePathCsv(const TruePathProfile& robust, const TruePathProfile& thesis) {
  std::string out =
      "roll_deg,robust_f,robust_area_mm2,robust_D_mm,robust_y_mm,thesis_f,thesis_area_mm2,thesis_D_mm,thesis_y_mm\n";
  const auto cells = [](const PoseMeasures& m) {
    char buf[160];
    if (!m.feasible) return std::string(",,,");
    std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,%.17g", m.f, m.area_mm2, m.D_mm, m.y_contact_mm);
    return std::string(buf);
  };
  for (size_t k = 0; k < robust.roll_deg.size(); ++k) {
    char roll[32];
    std::snprintf(roll, sizeof roll, "%.17g", robust.roll_deg[k]);
    out += std::string(roll) + "," + cells(robust.measures[k]) + "," +
           (k < thesis.measures.size() ? cells(thesis.measures[k]) : std::string(",,,")) + "\n";
  }
  return out;
}

Expected<std::vector<PhantomResult>> RunPhantomValidation(const PhantomValidationOptions& options) {
  std::vector<PhantomResult> results;
  bool stopped = false;  // once asked to stop, stay stopped
  const std::function<bool()> stop = [&] {
    return stopped = stopped || (options.stop_requested && options.stop_requested());
  };
  for (const PhantomCase& c : options.cases) {
    if (stop()) return results;
    ScrewPhantomOptions po;
    po.kind = c.kind;
    po.inclination_deg = c.inclination_deg;
    po.deviation_deg = c.deviation_deg;
    po.voxel_mm = options.voxel_mm;
    Expected<ScrewPhantom> phantom = MakeScrewPhantom(po);
    if (!phantom.ok()) return phantom.error();
    char name[96];
    std::snprintf(name, sizeof name, "%s_A%.0f_B%.0f", ScrewKindName(c.kind), c.inclination_deg, c.deviation_deg);
    const std::filesystem::path dir = options.out_dir / name;
    if (Expected<bool> ok = WriteScrewPhantom(*phantom, dir, /*force=*/true); !ok.ok()) return ok.error();
    PhantomResult result;
    result.phantom = c;
    result.static_voxels = phantom->static_voxels;
    result.moving_voxels = phantom->moving_voxels;
    if (options.run_paths) {
      Expected<PhantomMethodResult> robust = RunMethod(dir / "scene.toml", Method::kRobust, phantom->axis_direction_W,
                                                       dir / "robust", options.threads, stop);
      if (!robust.ok()) return robust.error();
      if (stopped) return results;
      Expected<PhantomMethodResult> thesis = RunMethod(dir / "scene.toml", Method::kThesis, phantom->axis_direction_W,
                                                       dir / "thesis", options.threads, stop);
      if (!thesis.ok()) return thesis.error();
      if (stopped) return results;
      result.robust = *robust;
      result.thesis = *thesis;
      Expected<PhantomMethodResult> congruence =
          RunMethod(dir / "scene.toml", Method::kRobust, phantom->axis_direction_W, dir / "congruence",
                    options.threads, stop, {.congruence = true, .uniform_mm = std::nullopt});
      if (!congruence.ok()) return congruence.error();
      if (stopped) return results;
      result.congruence = *congruence;
      Expected<PhantomMethodResult> ideal =
          RunMethod(dir / "scene.toml", Method::kRobust, phantom->axis_direction_W, dir / "congruence_uniform",
                    options.threads, stop, {.congruence = true, .uniform_mm = phantom->gap_mm});
      if (!ideal.ok()) return ideal.error();
      if (stopped) return results;
      result.congruence_uniform = *ideal;
    }
    Expected<TruePathProfile> robust_path =
        MeasureTruePath(*phantom, dir / "scene.toml", Method::kRobust, options.true_path_by_deg, options.threads);
    if (!robust_path.ok()) return robust_path.error();
    Expected<TruePathProfile> thesis_path =
        MeasureTruePath(*phantom, dir / "scene.toml", Method::kThesis, options.true_path_by_deg, options.threads);
    if (!thesis_path.ok()) return thesis_path.error();
    result.robust_true_path = *robust_path;
    result.thesis_true_path = *thesis_path;
    if (Expected<bool> ok = WriteFileAtomic(dir / "true_path.csv", TruePathCsv(*robust_path, *thesis_path)); !ok.ok())
      return ok.error();
    results.push_back(result);
  }
  return results;
}

std::string FormatPhantomResults(const std::vector<PhantomResult>& results) {
  std::string out =
      "phantom            true A/B      | robust: A/B        error  disp.  feas.  eval/step  s/step | thesis: A/B       "
      " error  feas.  eval/step  s/step | congruence: A/B  error  feas. | uniform layer: A/B  error  feas. | verdict\n";
  for (const PhantomResult& r : results) {
    char line[512];
    const auto ab = [](const PhantomMethodResult& m, char* buf, size_t n) {
      if (m.axis_valid)
        std::snprintf(buf, n, "%5.1f/%5.1f", m.inclination_deg, m.deviation_deg);
      else
        std::snprintf(buf, n, "%11s", "none");
    };
    char rab[32], tab[32], cab[32], uab[32];
    ab(r.robust, rab, sizeof rab);
    ab(r.thesis, tab, sizeof tab);
    ab(r.congruence, cab, sizeof cab);
    ab(r.congruence_uniform, uab, sizeof uab);
    std::snprintf(line, sizeof line,
                  "%-8s A%2.0f B%2.0f   %5.1f/%5.1f   |  %s  %6.2f %6.2f  %2d/%-2d  %8.1f  %6.2f |  %s  %6.2f  %2d/%-2d  %8.1f  %6.2f |"
                  "  %s %6.2f  %2d/%-2d |     %s %6.2f  %2d/%-2d | %s\n",
                  ScrewKindName(r.phantom.kind), r.phantom.inclination_deg, r.phantom.deviation_deg,
                  r.phantom.inclination_deg, r.phantom.deviation_deg, rab, r.robust.axis_error_deg,
                  r.robust.dispersion_deg, r.robust.feasible_steps, r.robust.steps, r.robust.evaluations_per_step,
                  r.robust.seconds_per_step, tab, r.thesis.axis_error_deg, r.thesis.feasible_steps, r.thesis.steps,
                  r.thesis.evaluations_per_step, r.thesis.seconds_per_step, cab, r.congruence.axis_error_deg,
                  r.congruence.feasible_steps, r.congruence.steps, uab, r.congruence_uniform.axis_error_deg,
                  r.congruence_uniform.feasible_steps, r.congruence_uniform.steps, r.passed() ? "PASS" : "FAIL");
    out += line;
  }
  out += "\nf along the true path (every pose congruent: an ideal criterion is constant; contract: step "
         "variation <= 5%, aligned pose not above its neighbours)\n"
         "phantom            | robust: step var.  spread  aligned/neigh. | thesis: step var.  spread  aligned/neigh.\n";
  for (const PhantomResult& r : results) {
    char line[256];
    std::snprintf(line, sizeof line, "%-8s A%2.0f B%2.0f   |          %6.1f%%  %5.1f%%  %8.3f      |          %6.1f%%  %5.1f%%  %8.3f\n",
                  ScrewKindName(r.phantom.kind), r.phantom.inclination_deg, r.phantom.deviation_deg,
                  100 * r.robust_true_path.max_step_variation, 100 * r.robust_true_path.spread,
                  r.robust_true_path.aligned_ratio, 100 * r.thesis_true_path.max_step_variation,
                  100 * r.thesis_true_path.spread, r.thesis_true_path.aligned_ratio);
    out += line;
  }
  return out;
}

}  // namespace jointsynth
