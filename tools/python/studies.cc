// The Python module's studies (tools/README.md): range-of-motion maps (sim/rom), the in-vivo
// comparison (sim/invivo) and the screw-joint phantom (sim/validation), each with the GIL released.
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "sim/invivo/invivo.h"
#include "sim/invivo/kinematics.h"
#include "sim/rom/rom_run.h"
#include "sim/run/output_folder.h"
#include "sim/run/run_files.h"
#include "sim/validation/screw_phantom.h"
#include "tools/python/binding.h"
#include "voxel/support/format.h"

namespace jointsynth::python {
namespace fs = std::filesystem;
namespace {

// rom(): the two grid axes as the CLI's --grid text, "DOF=FROM:TO:BY" (mm or degrees).
py::dict Rom(const PyScene& s, const std::vector<std::string>& axes, const std::optional<fs::path>& out,
             double threshold, int threads, const py::object& progress, bool resume, bool force, bool boundary,
             int max_nodes, bool cull) {
  CheckThreads(threads);
  if (axes.size() != 2)
    Raise(Error{"", 0, "grid", "expected exactly two grid axes, got " + std::to_string(axes.size())});
  if (max_nodes < -1)
    Raise(Error{"", 0, "max_nodes", "expected an integer >= 0, or -1 for all nodes; got " + std::to_string(max_nodes)});
  RomAxis a0 = Take(ParseRomAxis(axes[0], "grid"));
  RomAxis a1 = Take(ParseRomAxis(axes[1], "grid"));
  const RomGrid grid = Take(MakeRomGrid(std::move(a0), std::move(a1), "grid"));
  const Scene& scene = *s.scene;
  RomRunOptions options;
  options.threads = threads;
  options.cull = cull;
  options.max_new_nodes = max_nodes;
  options.threshold = threshold;
  options.out = out;
  options.resume = resume;
  options.force = force;
  options.boundary = boundary;
  options.start = std::chrono::steady_clock::now();
  Interruptible calls(progress);
  options.on_node = [&](const std::vector<RomNode>& nodes, size_t total) {
    const RomNode& n = nodes.back();
    std::string message;
    for (int a = 0; a < 2; ++a) {
      const RomAxis& ax = grid.axes[a];
      message += std::string(DofName(ax.dof)) + "=" + FormatDouble(DofToFileUnit(ax.dof, ax.values[a ? n.j : n.i])) + " ";
    }
    message += n.record.measures.feasible ? "f=" + FormatShort(n.record.measures.f, 5) : "infeasible";
    calls.Progress(nodes.size(), total, message);
  };
  options.stop_requested = [&] { return calls.StopRequested(); };
  Expected<RomRun> run = [&] {
    py::gil_scoped_release release;
    return MapRangeOfMotion(scene, grid, options);
  }();
  calls.RethrowIfPending();
  const RomRun map = Take(std::move(run));
  const RomRegion* region = map.region ? &*map.region : nullptr;
  py::dict texts;
  texts["rom_csv"] = RomCsv(scene, grid, map.nodes, region);
  texts["rom_json"] = RomJson(scene, grid, map.nodes, region, map.info);
  texts["resumed_nodes"] = map.resumed_nodes;
  return texts;
}

py::dict Invivo(const PyScene& s, const fs::path& fixed_kinematics, const fs::path& moving_kinematics,
                const std::optional<fs::path>& out, int threads, const py::object& progress, bool force, bool cull,
                bool allow_far, bool stability) {
  CheckThreads(threads);
  // As `jointsynth invivo`: the folder checked by its rules now (an earlier result is kept unless
  // forced, sim/run/output_folder.h) and the earlier result removed only when the new one is ready to be
  // written, so an interrupted or failed rerun leaves it whole; the kinematics are read first,
  // kinematics far from the scan refused.
  OutputFolderRules check_only = InvivoFolderRules();
  check_only.stale.clear();
  if (out)
    if (Expected<bool> open = OpenOutputFolder(*out, check_only, false, force); !open.ok()) Raise(open.error());
  const auto t0 = std::chrono::steady_clock::now();
  Scene scene = *s.scene;  // RunInvivo sets the copy's motion to the measured range
  Interruptible calls(progress);
  InvivoOptions options;
  options.threads = threads;
  options.evaluator.cull = cull;
  options.on_step = [&](const std::vector<StepRecord>& steps, size_t total) {
    calls.Progress(steps.size(), total, StepProgressText(scene.spec.motion, JointFrameOf(scene), steps.back()));
  };
  options.stop_requested = [&] { return calls.StopRequested(); };
  // As `invivo --stability`: the variants rerun the path after it, each reported to the progress
  // callback as "stability: <variant>" out of the variants' count.
  options.stability = stability;
  options.on_variant = [&](size_t done, size_t total, const std::string& name) {
    calls.Progress(done, total, "stability: " + name);
  };
  InvivoRunInfo info;
  info.scene_file = scene.spec.file.string();
  info.fixed_kinematics = fixed_kinematics.string();
  info.moving_kinematics = moving_kinematics.string();
  info.version = JOINTSYNTH_VERSION;
  info.threads = threads;
  Expected<InvivoResult> run = [&]() -> Expected<InvivoResult> {
    py::gil_scoped_release release;
    Expected<PoseSeries> fixed = ReadPoseSeries(fixed_kinematics);
    if (!fixed.ok()) return fixed.error();
    Expected<PoseSeries> moving = ReadPoseSeries(moving_kinematics);
    if (!moving.ok()) return moving.error();
    Expected<std::vector<MeasuredFrame>> measured = MeasuredMotions(scene, *fixed, *moving);
    if (!measured.ok()) return measured.error();
    if (!allow_far)
      if (std::optional<Error> far = CheckSubjectMatch(scene, *measured, moving_kinematics)) return *far;
    Expected<InvivoResult> ran = RunInvivo(scene, *measured, options);
    if (!ran.ok()) return ran.error();
    InvivoResult result = std::move(ran).value();
    info.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!result.stopped && out) {
      if (Expected<bool> open = OpenOutputFolder(*out, InvivoFolderRules(), false, force); !open.ok())
        return open.error();
      if (Expected<std::vector<fs::path>> written = WriteInvivoFolder(*out, scene, result, info); !written.ok())
        return written.error();
    }
    return result;
  }();
  calls.RethrowIfPending();
  const InvivoResult result = Take(std::move(run));
  RunInfo run_info;
  run_info.command = "simulate";
  run_info.version = JOINTSYNTH_VERSION;
  run_info.threads = threads;
  run_info.cull = cull;
  py::dict texts = RunTexts(scene, result.steps, run_info);
  texts["invivo_csv"] = InvivoCsv(scene, result);
  texts["invivo_json"] = InvivoJson(scene, result, info);
  texts["verdict"] = result.verdict.text;
  return texts;
}

py::dict PhantomJoint(const fs::path& out, const std::string& kind, double inclination_deg, double deviation_deg,
                      double voxel_mm, bool force) {
  ScrewPhantomOptions o;
  if (kind == "barrel") o.kind = ScrewKind::kBarrel;
  else if (kind == "torus") o.kind = ScrewKind::kTorus;
  else Raise(Error{"", 0, "kind", "expected barrel or torus, got '" + kind + "'"});
  o.inclination_deg = inclination_deg;
  o.deviation_deg = deviation_deg;
  o.voxel_mm = voxel_mm;
  Expected<ScrewPhantom> phantom = [&]() -> Expected<ScrewPhantom> {
    py::gil_scoped_release release;
    Expected<ScrewPhantom> p = MakeScrewPhantom(o);
    if (!p.ok()) return p.error();
    if (Expected<bool> w = WriteScrewPhantom(*p, out, force); !w.ok()) return w.error();
    return p;
  }();
  const ScrewPhantom p = Take(std::move(phantom));
  py::dict d;
  d["labels"] = out / "labels.nii.gz";
  d["scene"] = out / "scene.toml";
  d["truth"] = out / "truth.json";
  d["axis_direction"] = std::vector<double>{p.axis_direction_W.x(), p.axis_direction_W.y(), p.axis_direction_W.z()};
  d["axis_point_mm"] = std::vector<double>{p.axis_point_W_mm.x(), p.axis_point_W_mm.y(), p.axis_point_W_mm.z()};
  return d;
}

}  // namespace

void DefineStudies(py::module_& m) {
  m.def("_rom", &Rom, py::arg("scene"), py::arg("grid"), py::arg("out"), py::arg("threshold"), py::arg("threads"),
        py::arg("progress"), py::arg("resume"), py::arg("force"), py::arg("boundary"), py::arg("max_nodes"),
        py::arg("cull"));
  m.def("_invivo", &Invivo, py::arg("scene"), py::arg("fixed_kinematics"), py::arg("moving_kinematics"), py::arg("out"),
        py::arg("threads"), py::arg("progress"), py::arg("force"), py::arg("cull"), py::arg("allow_far"),
        py::arg("stability"));
  m.def("_phantom_joint", &PhantomJoint, py::arg("out"), py::arg("kind"), py::arg("inclination_deg"),
        py::arg("deviation_deg"), py::arg("voxel_mm"), py::arg("force"));
}

}  // namespace jointsynth::python
