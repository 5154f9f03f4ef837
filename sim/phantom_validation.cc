#include "sim/phantom_validation.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "sim/run_files.h"
#include "sim/scene.h"

namespace jointsynth {

std::vector<PhantomCase> DefaultPhantomCases() {
  return {{ScrewKind::kBarrel, 42, 16}, {ScrewKind::kBarrel, 25, 5},  {ScrewKind::kBarrel, 60, 30},
          {ScrewKind::kTorus, 42, 16},  {ScrewKind::kTorus, 30, 25},  {ScrewKind::kTorus, 55, 10}};
}

namespace {

Expected<PhantomMethodResult> RunMethod(const SceneSpec& base, Method method, const Eigen::Vector3d& true_axis,
                                        const std::filesystem::path& run_dir, int threads) {
  SceneSpec spec = base;
  spec.method = method;
  spec.ApplyMethodDefaults();
  Expected<Scene> scene = BuildScene(std::move(spec));
  if (!scene.ok()) return scene.error();
  const ContactModel model(*scene);
  PathSearchOptions search;
  search.threads = threads;
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<StepRecord> steps = RunPathSearch(model, search);
  PhantomMethodResult r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RunInfo info;
  info.command = "simulate";
  info.version = JOINTSYNTH_VERSION;
  info.threads = threads;
  info.total_seconds = r.seconds;
  if (Expected<bool> ok = WriteRunFolder(run_dir, *scene, steps, info); !ok.ok()) return ok.error();
  r.steps = static_cast<int>(steps.size());
  long evaluations = 0;
  for (const StepRecord& s : steps) {
    r.feasible_steps += s.measures.feasible;
    evaluations += s.evaluations;
  }
  r.evaluations_per_step = steps.empty() ? 0 : double(evaluations) / steps.size();
  r.seconds_per_step = steps.empty() ? 0 : r.seconds / steps.size();
  const AxisFit axis = FitPathAxis(*scene, steps);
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

Expected<std::vector<PhantomResult>> RunPhantomValidation(const PhantomValidationOptions& options) {
  std::vector<PhantomResult> results;
  for (const PhantomCase& c : options.cases) {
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
    Expected<SceneSpec> spec = LoadSceneFile(dir / "scene.toml");
    if (!spec.ok()) return spec.error();
    PhantomResult result;
    result.phantom = c;
    result.static_voxels = phantom->static_voxels;
    result.moving_voxels = phantom->moving_voxels;
    Expected<PhantomMethodResult> robust =
        RunMethod(*spec, Method::kRobust, phantom->axis_direction_W, dir / "robust", options.threads);
    if (!robust.ok()) return robust.error();
    Expected<PhantomMethodResult> thesis =
        RunMethod(*spec, Method::kThesis, phantom->axis_direction_W, dir / "thesis", options.threads);
    if (!thesis.ok()) return thesis.error();
    result.robust = *robust;
    result.thesis = *thesis;
    results.push_back(result);
  }
  return results;
}

std::string FormatPhantomResults(const std::vector<PhantomResult>& results) {
  std::string out =
      "phantom            true A/B      | robust: A/B        error  disp.  feas.  eval/step  s/step | thesis: A/B       "
      " error  feas.  eval/step  s/step | verdict\n";
  for (const PhantomResult& r : results) {
    char line[512];
    const auto ab = [](const PhantomMethodResult& m, char* buf, size_t n) {
      if (m.axis_valid)
        std::snprintf(buf, n, "%5.1f/%5.1f", m.inclination_deg, m.deviation_deg);
      else
        std::snprintf(buf, n, "%11s", "none");
    };
    char rab[32], tab[32];
    ab(r.robust, rab, sizeof rab);
    ab(r.thesis, tab, sizeof tab);
    std::snprintf(line, sizeof line,
                  "%-8s A%2.0f B%2.0f   %5.1f/%5.1f   |  %s  %6.2f %6.2f  %2d/%-2d  %8.1f  %6.2f |  %s  %6.2f  %2d/%-2d  %8.1f  %6.2f | %s\n",
                  ScrewKindName(r.phantom.kind), r.phantom.inclination_deg, r.phantom.deviation_deg,
                  r.phantom.inclination_deg, r.phantom.deviation_deg, rab, r.robust.axis_error_deg,
                  r.robust.dispersion_deg, r.robust.feasible_steps, r.robust.steps, r.robust.evaluations_per_step,
                  r.robust.seconds_per_step, tab, r.thesis.axis_error_deg, r.thesis.feasible_steps, r.thesis.steps,
                  r.thesis.evaluations_per_step, r.thesis.seconds_per_step, r.passed() ? "PASS" : "FAIL");
    out += line;
  }
  return out;
}

}  // namespace jointsynth
