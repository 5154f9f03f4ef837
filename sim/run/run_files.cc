#include "sim/run/run_files.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sim/scene/scene_file.h"
#include "voxel/base/atomic_file.h"

namespace jointsynth {

std::string FormatDouble(double value) {
  if (value == 0) return "0";  // also for −0
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, r.ptr);
}

std::string PathCsv(const MotionSpec& motion, const std::vector<StepRecord>& steps) {
  std::string out = kPathCsvHeader;
  out.append("\n");
  for (const StepRecord& s : steps) {
    out += FormatDouble(DofToFileUnit(motion.step, s.step_value));
    const PoseMeasures& m = s.measures;
    if (m.feasible) {
      for (int d = 0; d < kNumDofs; ++d) out.append(",").append(FormatDouble(DofToFileUnit(Dof(d), m.pose[d])));
      out.append(",").append(FormatDouble(m.volume_mm3) + "," + FormatDouble(m.D_mm) + "," +
             FormatDouble(m.area_mm2) + "," + FormatDouble(m.f));
    } else {
      out += ",,,,,,,,,,";
    }
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%.4f", s.seconds);
    out.append(",").append(std::to_string(s.iterations)).append(",").append(std::to_string(s.evaluations));
    out.append(",").append(s.stop_reason).append(",").append(seconds).append(",").append(s.decision).append("\n");
  }
  return out;
}

std::string TransformsCsv(const Scene& scene, const std::vector<StepRecord>& steps) {
  std::string out = "step";
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out.append(",m").append(std::to_string(r)).append(std::to_string(c));
  out += "\n";
  for (const StepRecord& s : steps) {
    if (!s.measures.feasible) continue;
    const Eigen::Matrix4d M =
        PoseToWorldMotion(s.measures.pose, scene.origin_W_mm, scene.R_WN).matrix();
    out += FormatDouble(DofToFileUnit(scene.spec.motion.step, s.step_value));
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) out.append(",").append(FormatDouble(M(r, c)));
    out += "\n";
  }
  return out;
}

namespace {
std::string Hex(double v) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%a", v);
  return buffer;
}
}  // namespace

std::string StateText(const std::vector<StepRecord>& steps) {
  // 20 fields: step feasible x y z roll pitch yaw y_contact y_noncontact D V A f seconds (hexadecimal
  // floats), iterations evaluations overlap_evaluations (integers), stop_reason, decision.
  std::string out = "# jointsynth run state v1\n";
  for (const StepRecord& s : steps) {
    const PoseMeasures& m = s.measures;
    out.append(Hex(s.step_value)).append(m.feasible ? " 1" : " 0");
    for (int d = 0; d < kNumDofs; ++d) out.append(" ").append(Hex(m.pose[d]));
    for (double v : {m.y_contact_mm, m.y_noncontact_mm, m.D_mm, m.volume_mm3, m.area_mm2, m.f, s.seconds})
      out.append(" ").append(Hex(v));
    for (int v : {s.iterations, s.evaluations, m.overlap_evaluations}) out.append(" ").append(std::to_string(v));
    out.append(" ").append(s.stop_reason).append(" ").append(s.decision).append("\n");
  }
  return out;
}

Expected<std::vector<StepRecord>> ParseStateText(const std::string& text, const std::filesystem::path& file) {
  std::vector<StepRecord> steps;
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::vector<std::string> f;
    for (std::string token; fields >> token;) f.push_back(token);
    if (f.size() != 20)
      return Error{file.string(), line_number, "", "expected 20 fields, got " + std::to_string(f.size())};
    const auto num = [&](size_t i, double* out) {
      char* end = nullptr;
      *out = std::strtod(f[i].c_str(), &end);
      return end && *end == '\0' && std::isfinite(*out);
    };
    StepRecord s;
    PoseMeasures& m = s.measures;
    bool ok = num(0, &s.step_value) && (f[1] == "0" || f[1] == "1");
    m.feasible = f[1] == "1";
    for (int d = 0; d < kNumDofs && ok; ++d) ok = num(2 + d, &m.pose[d]);
    double* slots[] = {&m.y_contact_mm, &m.y_noncontact_mm, &m.D_mm, &m.volume_mm3, &m.area_mm2, &m.f, &s.seconds};
    for (size_t i = 0; i < 7 && ok; ++i) ok = num(8 + i, slots[i]);
    double it = 0, ev = 0, ov = 0;
    // The three counts are whole numbers in [0, INT_MAX]: anything else is malformed (and its cast
    // to int would be undefined behaviour).
    const auto count = [](double v) { return v >= 0 && v <= std::numeric_limits<int>::max() && v == std::floor(v); };
    ok = ok && num(15, &it) && num(16, &ev) && num(17, &ov) && count(it) && count(ev) && count(ov);
    if (!ok) return Error{file.string(), line_number, "", "malformed number"};
    s.iterations = static_cast<int>(it);
    s.evaluations = static_cast<int>(ev);
    m.overlap_evaluations = static_cast<int>(ov);
    s.stop_reason = f[18];
    s.decision = f[19];
    steps.push_back(std::move(s));
  }
  return steps;
}

AxisFit FitPathAxis(const Scene& scene, const std::vector<StepRecord>& steps) {
  AnatomicalFrame frame;
  frame.superior = scene.spec.anatomy.superior;
  frame.anterior = scene.spec.anatomy.anterior;
  frame.medial = scene.spec.anatomy.medial;
  return FitAxis(FeasibleWorldMotions(scene, steps), scene.origin_W_mm, frame);
}

namespace {
nlohmann::json Vec(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }
}  // namespace

std::string RunJson(const Scene& scene, const std::vector<StepRecord>& steps, const AxisFit& axis,
                    const RunInfo& info) {
  nlohmann::ordered_json j;
  j["tool"] = "jointsynth";
  j["version"] = info.version;
  j["command"] = info.command;
  j["complete"] = info.complete;
  j["threads"] = info.threads;
  j["cull"] = info.cull;
  j["scene_file"] = scene.spec.file.string();
  j["scene"] = nlohmann::ordered_json::parse(SceneToJson(scene.spec));
  j["bodies"] = {
      {"fixed", {{"name", scene.fixed.name()}, {"voxels", scene.fixed.voxel_count()}, {"voxel_mm", scene.fixed.voxel_mm()}}},
      {"moving", {{"name", scene.moving.name()}, {"voxels", scene.moving.voxel_count()}, {"voxel_mm", scene.moving.voxel_mm()}}}};
  j["origin_mm"] = Vec(scene.origin_W_mm);
  int feasible = 0;
  long evaluations = 0;
  double step_seconds = 0;
  for (const StepRecord& s : steps) {
    feasible += s.measures.feasible;
    evaluations += s.evaluations;
    step_seconds += s.seconds;
  }
  j["totals"] = {{"steps", steps.size()},
                 {"steps_planned", StepValues(scene.spec.motion).size()},
                 {"feasible_steps", feasible},
                 {"evaluations", evaluations},
                 {"seconds_in_steps", step_seconds},
                 {"seconds_this_invocation", info.total_seconds},
                 {"seconds_per_step", steps.empty() ? 0.0 : step_seconds / steps.size()},
                 {"evaluations_per_step", steps.empty() ? 0.0 : double(evaluations) / steps.size()}};
  nlohmann::ordered_json a;
  if (axis.valid) {
    a["direction"] = Vec(axis.direction_W);
    a["point_mm"] = Vec(axis.point_W_mm);
    a["inclination_deg"] = axis.inclination_deg;
    a["deviation_deg"] = axis.deviation_deg;
    a["dispersion_deg"] = axis.dispersion_deg;
    a["total_rotation_deg"] = axis.total_rotation_deg;
    a["valid_steps"] = axis.valid_steps;
  } else {
    a["direction"] = nullptr;
    a["point_mm"] = nullptr;
    a["inclination_deg"] = nullptr;
    a["deviation_deg"] = nullptr;
    a["reason"] = "fewer than two feasible steps with a measurable rotation";
  }
  nlohmann::ordered_json per = nlohmann::ordered_json::array();
  for (const HelicalAxis& h : axis.per_step) {
    nlohmann::ordered_json e;
    e["valid"] = h.valid;
    e["angle_deg"] = h.angle_rad * 180 / M_PI;
    e["translation_mm"] = h.translation_mm;
    if (h.valid) {
      e["direction"] = Vec(h.direction_W);
      e["point_mm"] = Vec(h.point_W_mm);
    }
    per.push_back(e);
  }
  a["per_step"] = per;
  j["axis"] = a;
  return j.dump(2) + "\n";
}

Expected<bool> WriteRunFolder(const std::filesystem::path& dir, const Scene& scene,
                              const std::vector<StepRecord>& steps, const RunInfo& info) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Error{dir.string(), 0, "", "cannot create the run folder: " + ec.message()};
  const AxisFit axis = FitPathAxis(scene, steps);
  const std::pair<const char*, std::string> files[] = {
      {"scene.toml", PrintSceneToml(scene.spec)},
      {"state.txt", StateText(steps)},
      {"path.csv", PathCsv(scene.spec.motion, steps)},
      {"transforms.csv", TransformsCsv(scene, steps)},
      {"run.json", RunJson(scene, steps, axis, info)},
  };
  for (const auto& [name, text] : files) {
    Expected<bool> ok = WriteFileAtomic(dir / name, text);
    if (!ok.ok()) return ok.error();
  }
  return true;
}

Expected<std::vector<StepRecord>> ReadRunForResume(const std::filesystem::path& dir, const Scene& scene) {
  const auto read = [](const std::filesystem::path& p, std::string* out) {
    std::ifstream in(p, std::ios::binary);
    if (!in) return false;
    std::ostringstream ss;
    ss << in.rdbuf();
    *out = ss.str();
    return true;
  };
  std::string scene_text, state;
  if (!read(dir / "scene.toml", &scene_text) || !read(dir / "state.txt", &state))
    return Error{(dir / "state.txt").string(), 0, "",
                 "nothing to resume: the folder holds no state.txt/scene.toml of an earlier run"};
  if (scene_text != PrintSceneToml(scene.spec))
    return Error{(dir / "scene.toml").string(), 0, "",
                 "the run folder was made from a different scene (or different settings); "
                 "use another --out folder, or rerun without --resume and with --force"};
  Expected<std::vector<StepRecord>> steps = ParseStateText(state, dir / "state.txt");
  if (!steps.ok()) return steps.error();
  const std::vector<double> values = StepValues(scene.spec.motion);
  if (steps->size() > values.size())
    return Error{(dir / "state.txt").string(), 0, "", "more steps than the scene's motion has"};
  for (size_t k = 0; k < steps->size(); ++k)
    if ((*steps)[k].step_value != values[k])
      return Error{(dir / "state.txt").string(), static_cast<int>(k + 2), "",
                   "step values do not match the scene's motion"};
  return steps;
}

}  // namespace jointsynth
