#include "sim/run/method_comparison.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <string_view>

#include "sim/run/run_files.h"
#include "sim/run/run_report.h"
#include "voxel/support/atomic_file.h"

namespace jointsynth {
namespace {

Expected<MethodRun> RunOne(const std::filesystem::path& scene_file, Method method, const std::filesystem::path& dir,
                           const CompareOptions& options, Scene* scene_out) {
  SceneLoadOptions load = options.load;
  load.method = method;
  Expected<Scene> scene = LoadScene(scene_file, load);
  if (!scene.ok()) return scene.error();
  Expected<MethodRun> run = RunMethodToFolder(
      *scene, dir, options.threads, options.cull,
      [&](size_t done, size_t total) {
        if (options.on_step) options.on_step(method, done, total);
      },
      options.stop_requested);
  *scene_out = std::move(scene).value();
  return run;
}

// Concatenation by append: GCC 12 reports a false -Wrestrict for `"literal" + std::string&&`.
std::string Cat(std::initializer_list<std::string_view> parts) {
  std::string out;
  for (std::string_view p : parts) out.append(p);
  return out;
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

Expected<MethodRun> RunMethodToFolder(const Scene& scene, const std::filesystem::path& run_dir, int threads,
                                      bool cull, const std::function<void(size_t done, size_t total)>& on_step,
                                      const std::function<bool()>& stop_requested) {
  const ContactModel model(scene, threads);
  MethodRun run;
  run.method = scene.spec.method;
  RunInfo info;
  info.command = "simulate";
  info.version = JOINTSYNTH_VERSION;
  info.threads = threads;
  info.cull = cull;
  PathSearchOptions search;
  search.threads = threads;
  search.evaluator.cull = cull;
  if (on_step) search.on_step = [&](const std::vector<StepRecord>& done, size_t total) { on_step(done.size(), total); };
  if (stop_requested) search.stop_requested = [&] { return run.stopped = run.stopped || stop_requested(); };
  const auto t0 = std::chrono::steady_clock::now();
  run.steps = RunPathSearch(model, search);
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (run.stopped) return run;
  info.total_seconds = run.seconds;
  if (Expected<bool> ok = WriteRunFolder(run_dir, scene, run.steps, info); !ok.ok()) return ok.error();
  long evaluations = 0;
  for (const StepRecord& s : run.steps) {
    run.feasible_steps += s.measures.feasible;
    evaluations += s.evaluations;
  }
  const double n = std::max<size_t>(run.steps.size(), 1);
  run.evaluations_per_step = evaluations / n;
  run.seconds_per_step = run.seconds / n;
  run.axis = FitPathAxis(scene, run.steps);
  return run;
}

OutputFolderRules ComparisonFolderRules() {
  // --force removes the whole earlier comparison before the new one starts, so that an interrupted
  // or failed comparison never leaves an earlier compare.md beside the new thesis/.
  return OutputFolderRules{"compare.md", "comparison", false,
                           {"compare.md", "compare.csv", "thesis", "robust", "dofs.svg", "dofs.png", "measures.svg",
                            "measures.png"}};
}

Expected<MethodComparison> CompareMethods(const std::filesystem::path& scene_file,
                                          const std::filesystem::path& out_dir, const CompareOptions& options) {
  MethodComparison c;
  c.scene_file = scene_file;
  Scene thesis_scene, robust_scene;
  Expected<MethodRun> thesis = RunOne(scene_file, Method::kThesis, out_dir / "thesis", options, &thesis_scene);
  if (!thesis.ok()) return thesis.error();
  c.thesis = std::move(thesis).value();
  if ((c.stopped = c.thesis.stopped)) return c;
  Expected<MethodRun> robust = RunOne(scene_file, Method::kRobust, out_dir / "robust", options, &robust_scene);
  if (!robust.ok()) return robust.error();
  c.robust = std::move(robust).value();
  if ((c.stopped = c.robust.stopped)) return c;
  c.step_label = StepAxisLabel(robust_scene.spec);
  if (c.thesis.axis.valid && c.robust.axis.valid)
    c.axes_angle_deg = std::acos(std::min(1.0, std::abs(c.thesis.axis.direction_W.normalized().dot(
                                                   c.robust.axis.direction_W.normalized())))) *
                       180 / M_PI;

  if (Expected<bool> ok = WriteFileAtomic(out_dir / "compare.md", ComparisonMarkdown(c)); !ok.ok())
    return ok.error();
  if (Expected<bool> ok = WriteFileAtomic(out_dir / "compare.csv", ComparisonCsv(c, robust_scene.spec.motion, JointFrameOf(robust_scene)));
      !ok.ok())
    return ok.error();
  std::vector<PathTable> tables;
  for (const char* name : {"thesis", "robust"}) {
    Expected<PathTable> table = ReadPathCsv(out_dir / name / "path.csv", name);
    if (!table.ok()) return table.error();
    tables.push_back(std::move(table).value());
  }
  for (PlotFormat format : {PlotFormat::kSvg, PlotFormat::kPng}) {
    Expected<std::vector<std::filesystem::path>> plots =
        WritePathPlots(tables, c.step_label, out_dir, format, 1200, 900,
                       "thesis vs robust");
    if (!plots.ok()) return plots.error();
  }
  return c;
}

std::string ComparisonMarkdown(const MethodComparison& c) {
  std::string out = "# jointsynth compare: ";
  out += c.scene_file.string();
  out += "\n\n"
                    "Both methods on the same scene (thesis: DESIGN §3–§9; robust: DESIGN §16). The axis is the one\n"
                    "fitted to all feasible frames; its dispersion is the RMS angle of the per-step axes about it.\n\n"
                    "| | thesis | robust |\n|---|---|---|\n";
  const auto row = [&](const std::string& name, const std::string& a, const std::string& b) {
    for (const std::string* piece : {&name, &a, &b}) out.append("| ").append(*piece).append(" ");
    out.append("|\n");
  };
  const auto axis = [](const MethodRun& r, int what) -> std::string {
    if (!r.axis.valid) return "undefined";
    switch (what) {
      case 0: return Fixed(r.axis.inclination_deg, 2);
      case 1: return Fixed(r.axis.deviation_deg, 2);
      case 2: return Fixed(r.axis.dispersion_deg, 2);
      case 3: return Fixed(r.axis.total_rotation_deg, 2);
      default: {
        const Eigen::Vector3d d = r.axis.direction_W;
        return Cat({"(", Fixed(d.x(), 4), ", ", Fixed(d.y(), 4), ", ", Fixed(d.z(), 4), ")"});
      }
    }
  };
  row("axis direction (world)", axis(c.thesis, 4), axis(c.robust, 4));
  row("inclination (deg)", axis(c.thesis, 0), axis(c.robust, 0));
  row("deviation (deg)", axis(c.thesis, 1), axis(c.robust, 1));
  row("dispersion (deg)", axis(c.thesis, 2), axis(c.robust, 2));
  row("total rotation (deg)", axis(c.thesis, 3), axis(c.robust, 3));
  row("feasible steps", std::to_string(c.thesis.feasible_steps) + "/" + std::to_string(c.thesis.steps.size()),
      std::to_string(c.robust.feasible_steps) + "/" + std::to_string(c.robust.steps.size()));
  row("evaluations per step", Fixed(c.thesis.evaluations_per_step, 1), Fixed(c.robust.evaluations_per_step, 1));
  row("seconds per step", Fixed(c.thesis.seconds_per_step, 3), Fixed(c.robust.seconds_per_step, 3));
  const auto mean_f = [](const MethodRun& r) -> std::string {
    double sum = 0;
    int n = 0;
    for (const StepRecord& s : r.steps)
      if (s.measures.feasible) sum += s.measures.f, ++n;
    return n ? Fixed(sum / n, 3) : "none";
  };
  row("mean f (each method's own measures)", mean_f(c.thesis), mean_f(c.robust));
  out += "\n";
  if (c.thesis.axis.valid && c.robust.axis.valid)
    out += "Angle between the two axes: " + Fixed(c.axes_angle_deg, 2) + " deg.\n";
  else
    out += "Angle between the two axes: undefined (a method has no axis).\n";
  out += "\nf is not comparable across the methods: each uses its own measures. Per-step poses: compare.csv;\n"
         "overlaid paths: dofs.svg, measures.svg; the runs: thesis/, robust/.\n";
  return out;
}

std::string ComparisonCsv(const MethodComparison& c, const MotionSpec& motion, const JointFrame& joint) {
  std::string out = "step";  // path.csv's column names, prefixed by the method
  for (const char* m : {"thesis", "robust"}) {
    for (const char* column : kPoseColumns) out += Cat({",", m, "_", column});
    out += Cat({",", m, "_f,", m, "_area_mm2,", m, "_D_mm,", m, "_decision"});
  }
  // The joint coordinates last (appended, so that readers of the earlier columns are unaffected).
  for (const char* m : {"thesis", "robust"})
    for (const char* column : kJointCoordinateColumns) out += Cat({",", m, "_", column});
  out += "\n";
  const size_t n = std::max(c.thesis.steps.size(), c.robust.steps.size());
  for (size_t k = 0; k < n; ++k) {
    const StepRecord* any = k < c.robust.steps.size() ? &c.robust.steps[k] : &c.thesis.steps[k];
    const double step = motion.StepValueInFileUnit(any->step_value);
    out += FormatDouble(step);
    std::string joints;
    for (const MethodRun* r : {&c.thesis, &c.robust}) {
      if (k >= r->steps.size() || !r->steps[k].measures.feasible) {
        out += std::string(kNumDofs + 3, ',') + "," + (k < r->steps.size() ? std::string(StepDecisionName(r->steps[k].decision)) : "");
        joints += std::string(kNumJointCoordinates, ',');
        continue;
      }
      const PoseMeasures& m = r->steps[k].measures;
      const std::pair<Dof, double> exact[] = {{motion.step, step}};
      out += PoseFields(m.pose, exact);
      out += Cat({",", FormatDouble(m.f), ",", FormatDouble(m.area_mm2), ",", FormatDouble(m.D_mm), ",",
                  StepDecisionName(r->steps[k].decision)});
      joints += JointCoordinateFields(joint, m.pose);
    }
    out += joints + "\n";
  }
  return out;
}

}  // namespace jointsynth
