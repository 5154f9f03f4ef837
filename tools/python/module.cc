// The Python module's C++ half, `jointsynth._jointsynth` (tools/README.md, docs/python.md):
// errors, scenes (load, from two bones, print, contact, simulate, surfaces) and the OpenSim export.
// Thin like the CLI: every call converts its arguments, runs library functions with the GIL
// released, and returns what the libraries return (texts of the run files, dicts of measures); the
// Python layer (jointsynth/__init__.py) turns the texts into numpy arrays by their headers.
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "sim/run/opensim_export.h"
#include "sim/run/run_files.h"
#include "sim/run/run_report.h"
#include "sim/run/scene_surfaces.h"
#include "sim/run/simulation.h"
#include "sim/scene/joint_scene.h"
#include "sim/scene/scene_file.h"
#include "sim/search/pose_measure_fields.h"
#include "sim/search/press_v0.h"
#include "tools/python/binding.h"
#include "voxel/support/atomic_file.h"
#include "voxel/support/parallel.h"

namespace jointsynth::python {
namespace fs = std::filesystem;

py::dict RunTexts(const Scene& scene, const std::vector<StepRecord>& steps, const RunInfo& info) {
  // The texts a run folder holds (run.json with the other files' hashes), written or not.
  py::dict texts;
  for (const auto& [name, text] : RunFolderTexts(scene, steps, info))
    if (name == "path.csv" || name == "transforms.csv" || name == "run.json") {
      std::string key = name;
      key[key.find('.')] = '_';
      texts[py::str(key)] = text;
    }
  return texts;
}

namespace {

std::optional<Method> ParseMethod(const std::optional<std::string>& name) {
  if (!name) return std::nullopt;
  if (*name == "robust") return Method::kRobust;
  if (*name == "thesis") return Method::kThesis;
  Raise(Error{"", 0, "method", "expected robust or thesis, got '" + *name + "'"});
}

SceneLoadOptions LoadOptions(const std::optional<fs::path>& data, const std::optional<std::string>& method) {
  SceneLoadOptions options;
  options.data_dir = data;
  options.method = ParseMethod(method);
  return options;
}

PyScene LoadPyScene(const fs::path& file, const std::optional<fs::path>& data, const std::optional<std::string>& method) {
  const SceneLoadOptions options = LoadOptions(data, method);
  Expected<Scene> scene = [&] {
    py::gil_scoped_release release;
    return LoadScene(file, options);
  }();
  return PyScene{std::make_shared<const Scene>(Take(std::move(scene)))};
}

// Scene.from_bones: what `jointsynth joint-scene` does, the scene read back from its own text.
PyScene SceneFromBones(const std::string& fixed, const std::string& moving, const std::string& side,
                       const std::vector<double>& superior, const std::string& step, std::optional<double> from,
                       std::optional<double> to, std::optional<double> by, double voxel_mm, const std::string& frame,
                       const std::string& method, const std::string& fixed_name, const std::string& moving_name,
                       const std::optional<fs::path>& data, const std::optional<fs::path>& out, bool force) {
  JointSceneOptions o;
  o.data_dir = data;
  if (!o.data_dir)
    if (const char* env = std::getenv("JOINTSYNTH_DATA"); env && *env) o.data_dir = fs::path(env);
  if (side == "right") o.side = FootSide::kRight;
  else if (side == "left") o.side = FootSide::kLeft;
  else Raise(Error{"", 0, "side", "expected right or left, got '" + side + "'"});
  if (frame == "anatomy") o.frame = FrameChoice::kAnatomy;
  else if (frame == "scanner") o.frame = FrameChoice::kScanner;
  else Raise(Error{"", 0, "frame", "expected anatomy or scanner, got '" + frame + "'"});
  o.method = *ParseMethod(method);
  const std::optional<Dof> dof = ParseDofName(step);
  if (!dof) Raise(Error{"", 0, "step", "expected yaw, roll, pitch, horizontal or depth, got '" + step + "'"});
  o.step = *dof;
  if (superior.size() != 3)
    Raise(Error{"", 0, "superior", "expected 3 numbers x, y, z, got " + std::to_string(superior.size())});
  o.superior = Eigen::Vector3d(superior[0], superior[1], superior[2]);
  if (from) o.from = DofFromFileUnit(o.step, *from);
  if (to) o.to = DofFromFileUnit(o.step, *to);
  if (by) o.by = DofFromFileUnit(o.step, *by);
  o.voxel_mm = voxel_mm;
  o.fixed_name = fixed_name;
  o.moving_name = moving_name;
  if (out) o.out_name = out->filename().string();
  o.fixed = Take(ParseBoneArgument(fixed, "fixed", o.data_dir));
  o.moving = Take(ParseBoneArgument(moving, "moving", o.data_dir));
  if (out && fs::exists(*out) && !force) Raise(Error{"", 0, "out", out->string() + " exists; pass force=True to overwrite it"});
  const fs::path file = out ? *out : fs::current_path() / o.out_name;
  SceneLoadOptions load;
  load.data_dir = o.data_dir;
  Expected<Scene> scene = [&]() -> Expected<Scene> {
    py::gil_scoped_release release;
    Expected<JointScene> made = MakeJointScene(o, &MeasurePressV0);
    if (!made.ok()) return made.error();
    if (out)
      if (Expected<bool> written = WriteFileAtomic(*out, made->toml); !written.ok()) return written.error();
    Expected<SceneSpec> spec = ParseSceneString(made->toml, file, load);
    if (!spec.ok()) return spec.error();
    return BuildScene(std::move(spec).value());
  }();
  return PyScene{std::make_shared<const Scene>(Take(std::move(scene)))};
}

// The pose argument: 6 numbers x, y, z (mm), roll, pitch, yaw (degrees), or None for the scene's
// first step (as `jointsynth contact` without --pose).
PoseVector PoseArgument(const Scene& scene, const std::optional<std::vector<double>>& pose_file_units) {
  PoseVector pose = scene.spec.motion.initial;
  pose[static_cast<int>(scene.spec.motion.step)] = scene.spec.motion.from;
  if (!pose_file_units) return pose;
  if (pose_file_units->size() != kNumDofs)
    Raise(Error{"", 0, "pose", "expected 6 numbers x, y, z, roll, pitch, yaw (mm, degrees), got " +
                                   std::to_string(pose_file_units->size())});
  for (int d = 0; d < kNumDofs; ++d) {
    if (!std::isfinite((*pose_file_units)[d]))
      Raise(Error{"", 0, "pose", std::string(DofName(Dof(d))) + " is not a finite number"});
    pose[d] = DofFromFileUnit(Dof(d), (*pose_file_units)[d]);
  }
  return pose;
}

py::dict Contact(const PyScene& s, const std::optional<std::vector<double>>& pose_arg, bool fixed_y, bool cull,
                 bool sweep) {
  const Scene& scene = *s.scene;
  const PoseVector pose = PoseArgument(scene, pose_arg);
  const bool congruence = scene.spec.motion.criterion == Criterion::kCongruence;
  if (congruence && fixed_y)
    Raise(Error{"", 0, "fixed_y", "criterion = \"congruence\" always solves the translation along the load"});
  const PoseMeasures m = [&] {
    py::gil_scoped_release release;
    const ContactModel model(scene, DefaultThreadCount());  // bitwise the same at any count
    ContactEvaluator evaluator(model, EvaluatorOptions{.cull = cull, .bullet_sweep = sweep});
    return fixed_y ? evaluator.EvaluateAtFixedY(pose) : evaluator.Evaluate(pose);
  }();
  py::dict out;
  py::array_t<double> p(kNumDofs);
  for (int d = 0; d < kNumDofs; ++d) p.mutable_at(d) = DofToFileUnit(Dof(d), m.pose[d]);
  out["pose"] = p;
  out["fixed_y"] = fixed_y;
  out["feasible"] = m.feasible;
  std::vector<NamedMeasure> fields = PoseMeasureFields(m, !fixed_y);
  if (congruence) fields = CongruenceMeasureFields(m);
  for (const NamedMeasure& field : fields) {
    const std::string name(field.name);
    if (!field.value) out[name.c_str()] = py::none();
    else if (field.count) out[name.c_str()] = static_cast<int64_t>(*field.value);
    else out[name.c_str()] = *field.value;
  }
  out["reason"] = m.feasible ? py::object(py::none()) : py::object(py::str(m.reason));
  return out;
}

py::dict SimulateScene(const PyScene& s, const std::optional<fs::path>& out, int threads, const py::object& progress,
                       bool resume, bool force, int max_steps, bool cull, bool report, bool exhaustive) {
  CheckThreads(threads);
  if (max_steps < -1)
    Raise(Error{"", 0, "max_steps", "expected an integer >= 0, or -1 for all steps; got " + std::to_string(max_steps)});
  if (report && !out) Raise(Error{"", 0, "report", "a report is written into the run folder: give out"});
  const Scene& scene = *s.scene;
  SimulationOptions options;
  options.kind = exhaustive ? SearchKind::kExhaustive : SearchKind::kFletcherReeves;
  options.threads = threads;
  options.cull = cull;
  options.max_new_steps = max_steps;
  options.out = out;
  options.resume = resume;
  options.force = force;
  options.start = std::chrono::steady_clock::now();
  Interruptible calls(progress);
  options.on_step = [&](const std::vector<StepRecord>& steps, size_t total) {
    calls.Progress(steps.size(), total, StepProgressText(scene.spec.motion, JointFrameOf(scene), steps.back()));
  };
  options.stop_requested = [&] { return calls.StopRequested(); };
  std::optional<Error> report_error;
  Expected<Simulation> run = [&] {
    py::gil_scoped_release release;
    Expected<Simulation> r = Simulate(scene, options);
    if (r.ok() && report && !r->stopped) {
      RunReportOptions report_options;
      report_options.frames.threads = threads;
      report_options.invocation_start = options.start;
      report_options.stop_requested = [&] { return calls.StopRequested(); };  // KeyboardInterrupt: no report
      Expected<RunReport> written = WriteRunReport(scene, *out, report_options);
      if (!written.ok()) report_error = written.error();
    }
    return r;
  }();
  calls.RethrowIfPending();  // a KeyboardInterrupt (or the callback's error), after the folder is consistent
  Simulation sim = Take(std::move(run));
  if (report_error) Raise(*report_error);
  py::dict texts = RunTexts(scene, sim.steps, sim.info);
  texts["resumed_steps"] = sim.resumed_steps;
  texts["total_steps"] = StepValues(scene.spec.motion).size();
  return texts;
}

std::vector<fs::path> ExportOpenSim(const fs::path& run, const fs::path& out, const std::string& model_name,
                                    const std::string& joint_name, double density_kg_m3, bool force) {
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out)) && !force)
    Raise(Error{out.string(), 0, "", "exists; pass force=True to overwrite it"});
  OpenSimExportOptions options;
  options.model_name = model_name;
  options.joint_name = joint_name;
  options.density_kg_m3 = density_kg_m3;
  Expected<std::vector<fs::path>> files = [&]() -> Expected<std::vector<fs::path>> {
    py::gil_scoped_release release;
    Expected<Scene> scene = LoadScene(run / "scene.toml");
    if (!scene.ok()) return scene.error();
    Expected<std::vector<StepRecord>> steps = ReadRunForResume(run, *scene);
    if (!steps.ok()) return steps.error();
    return WriteOpenSimExport(out, *scene, *steps, options);
  }();
  return Take(std::move(files));
}

py::dict SceneInfo(const PyScene& s) {
  const Scene& scene = *s.scene;
  const MotionSpec& motion = scene.spec.motion;
  py::dict d;
  d["file"] = scene.spec.file;
  d["method"] = scene.spec.method == Method::kRobust ? "robust" : "thesis";
  d["step"] = std::string(DofName(motion.step));
  d["step_unit"] = std::string(DofUnit(motion.step));
  std::vector<double> values;
  for (const double v : StepValues(motion)) values.push_back(motion.StepValueInFileUnit(v));
  d["step_values"] = py::array_t<double>(static_cast<py::ssize_t>(values.size()), values.data());
  d["fixed"] = scene.fixed.name();
  d["moving"] = scene.moving.name();
  d["voxel_mm"] = scene.fixed.voxel_mm();
  d["origin_mm"] = py::array_t<double>(3, scene.origin_W_mm.data());
  py::array_t<double> R({3, 3});
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R.mutable_at(i, j) = scene.R_WN(i, j);
  d["R_WN"] = R;
  const AnatomicalFrame& a = scene.spec.anatomy;
  py::dict anatomy;
  anatomy["superior"] = py::array_t<double>(3, a.superior_W.data());
  anatomy["anterior"] = py::array_t<double>(3, a.anterior_W.data());
  anatomy["medial"] = py::array_t<double>(3, a.medial_W.data());
  d["anatomy"] = anatomy;
  return d;
}

}  // namespace

PYBIND11_MODULE(_jointsynth, m) {
  m.doc() = "jointsynth's C++ core (use the `jointsynth` package, not this module)";
  m.attr("__version__") = JOINTSYNTH_VERSION;
  // Errors in user input become jointsynth.Error (jointsynth/_error.py), carrying file, line, field.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputErrorForPython& e) {
      const Error& error = e.error();
      py::object cls = py::module_::import("jointsynth._error").attr("Error");
      py::object value = cls(error.ToString(), error.file, error.line, error.field, error.message);
      PyErr_SetObject(cls.ptr(), value.ptr());
    }
  });

  py::class_<PyScene>(m, "_Scene")
      .def_static("load", &LoadPyScene, py::arg("file"), py::arg("data") = py::none(), py::arg("method") = py::none())
      .def_static("from_bones", &SceneFromBones, py::arg("fixed"), py::arg("moving"), py::arg("side"),
                  py::arg("superior"), py::arg("step"), py::arg("from_"), py::arg("to"), py::arg("by"),
                  py::arg("voxel_mm"), py::arg("frame"), py::arg("method"), py::arg("fixed_name"),
                  py::arg("moving_name"), py::arg("data"), py::arg("out"), py::arg("force"))
      .def("info", &SceneInfo)
      .def("toml", [](const PyScene& s) { return PrintSceneToml(s.scene->spec); })
      .def("contact", &Contact, py::arg("pose"), py::arg("fixed_y"), py::arg("cull"), py::arg("sweep"))
      .def("simulate", &SimulateScene, py::arg("out"), py::arg("threads"), py::arg("progress"), py::arg("resume"),
           py::arg("force"), py::arg("max_steps"), py::arg("cull"), py::arg("report"), py::arg("exhaustive"))
      .def("write_surfaces", [](const PyScene& s, const fs::path& dir) {
        Expected<std::array<fs::path, 2>> files = [&] {
          py::gil_scoped_release release;
          return WriteSceneSurfacesStl(dir, *s.scene);
        }();
        const std::array<fs::path, 2> paths = Take(std::move(files));
        return std::vector<fs::path>(paths.begin(), paths.end());
      }, py::arg("dir"));
  m.def("_export_opensim", &ExportOpenSim, py::arg("run"), py::arg("out"), py::arg("model_name"),
        py::arg("joint_name"), py::arg("density_kg_m3"), py::arg("force"));
  DefineStudies(m);
}

}  // namespace jointsynth::python
