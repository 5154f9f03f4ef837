#include "sim/run/run_files.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string_view>

#include <nlohmann/json.hpp>

#include "sim/scene/scene_file.h"
#include "sim/search/method.h"
#include "voxel/support/atomic_file.h"
#include "voxel/base/demand.h"
#include "voxel/support/hash.h"
#include "voxel/support/input_file.h"

namespace jointsynth {

namespace {
constexpr std::pair<StepStop, std::string_view> kStepStopNames[] = {
    {StepStop::kConverged, "converged"},   {StepStop::kMaxIterations, "max_iterations"},
    {StepStop::kLineSearchStalled, "line_search_stalled"}, {StepStop::kInfeasible, "infeasible"},
    {StepStop::kGrid, "grid"},             {StepStop::kPolishFailed, "polish_failed"}};
constexpr std::pair<StepDecision, std::string_view> kStepDecisionNames[] = {
    {StepDecision::kWarmStart, "warm_start"}, {StepDecision::kPolished, "polished"},
    {StepDecision::kCapture, "capture"},      {StepDecision::kPredicted, "predicted"},
    {StepDecision::kGrid, "grid"},            {StepDecision::kNone, "none"}};

template <class E, size_t N>
std::string_view NameOf(const std::pair<E, std::string_view> (&names)[N], E value) {
  for (const auto& [e, name] : names)
    if (e == value) return name;
  JOINTSYNTH_DEMAND(false);
  return "";
}

template <class E, size_t N>
std::optional<E> ValueOf(const std::pair<E, std::string_view> (&names)[N], std::string_view text) {
  for (const auto& [e, name] : names)
    if (name == text) return e;
  return std::nullopt;
}
}  // namespace

std::string_view StepStopName(StepStop stop) { return NameOf(kStepStopNames, stop); }
std::string_view StepDecisionName(StepDecision decision) { return NameOf(kStepDecisionNames, decision); }
std::optional<StepStop> ParseStepStop(std::string_view name) { return ValueOf(kStepStopNames, name); }
std::optional<StepDecision> ParseStepDecision(std::string_view name) { return ValueOf(kStepDecisionNames, name); }

std::string PoseFields(const PoseVector& pose, std::span<const std::pair<Dof, double>> exact) {
  std::string out;
  for (int d = 0; d < kNumDofs; ++d) {
    double value = DofToFileUnit(Dof(d), pose[d]);
    for (const auto& [dof, printed] : exact)
      if (dof == Dof(d)) value = printed;
    out.append(",").append(FormatDouble(value));
  }
  return out;
}

std::string JointCoordinateFields(const JointFrame& joint, const PoseVector& pose) {
  std::string out;
  for (double v : joint.OfPose(pose)) out.append(",").append(FormatDouble(v));
  return out;
}

std::string PathCsv(const MotionSpec& motion, const JointFrame& joint, const std::vector<StepRecord>& steps) {
  std::string out = kPathCsvHeader;
  out.append("\n");
  for (const StepRecord& s : steps) {
    // The stepped DOF's column holds exactly from + k·by: printed like `step`, without the
    // degree/radian round trip's noise (−11, not −10.999999999999998).
    const double step = motion.StepValueInFileUnit(s.step_value);
    out += FormatDouble(step);
    const PoseMeasures& m = s.measures;
    const bool congruence = m.feasible && m.congruence.has_value();
    if (m.feasible) {
      const std::pair<Dof, double> exact[] = {{motion.step, step}};
      out.append(PoseFields(m.pose, exact));
      if (congruence) out += ",,,,";
      else
        out.append(",").append(FormatDouble(m.volume_mm3) + "," + FormatDouble(m.D_mm) + "," +
                               FormatDouble(m.area_mm2) + "," + FormatDouble(m.f));
    } else {
      out += ",,,,,,,,,,";
    }
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%.4f", s.seconds);
    out.append(",").append(std::to_string(s.iterations)).append(",").append(std::to_string(s.evaluations));
    out.append(",").append(StepStopName(s.stop_reason)).append(",").append(seconds).append(",");
    out.append(StepDecisionName(s.decision));
    if (congruence) {
      const CongruenceMeasures& c = *m.congruence;
      for (double v : {c.energy_mm4, c.elastic_energy_mm4, c.spring_energy_mm4, c.contact_area_mm2,
                       c.mean_penetration_mm, c.peak_penetration_mm, c.load_residual_mm3, c.approach_mm})
        out.append(",").append(FormatDouble(v));
    } else {
      out += ",,,,,,,,";
    }
    out.append(m.feasible ? JointCoordinateFields(joint, m.pose) : std::string(",,,,,,"));
    out.append("\n");
  }
  return out;
}

std::string StepProgressText(const MotionSpec& motion, const JointFrame& joint, const StepRecord& s) {
  std::string text = std::string(DofName(motion.step)) + "=" + FormatDouble(motion.StepValueInFileUnit(s.step_value)) +
                     " " + std::string(DofUnit(motion.step));
  if (!s.measures.feasible) return text + "  infeasible";
  if (s.measures.congruence)
    text += "  U=" + FormatShort(s.measures.congruence->energy_mm4, 4) + " mm4";
  else
    text += "  f=" + FormatShort(s.measures.f, 4) + (motion.criterion == Criterion::kHamilton ? " mm" : " mm2");
  const JointCoordinates q = joint.OfPose(s.measures.pose);
  return text + "  DF " + FormatFixed(q[0], 1) + " INV " + FormatFixed(q[1], 1) + " IR " + FormatFixed(q[2], 1) + " deg";
}

double RemainingSecondsEstimate(std::span<const double> step_seconds, size_t total) {
  if (step_seconds.empty() || step_seconds.size() >= total) return 0;
  double sum = 0;
  for (double s : step_seconds) sum += s;
  return sum / static_cast<double>(step_seconds.size()) * static_cast<double>(total - step_seconds.size());
}

double RemainingSecondsBetweenFinishes(size_t first_done, double first_s, size_t done, double now_s, size_t total) {
  if (done >= total) return 0;
  if (done <= first_done) return -1;
  return (now_s - first_s) / static_cast<double>(done - first_done) * static_cast<double>(total - done);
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
    out += FormatDouble(scene.spec.motion.StepValueInFileUnit(s.step_value));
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

constexpr std::string_view kStateHeaderV1 = "# jointsynth run state v1";
constexpr std::string_view kStateHeader = kStateHeaderLine;
constexpr std::string_view kChecksumPrefix = "# checksum fnv1a64 ";

// The checksum is FNV-1a, 64 bits (voxel/support/hash.h): not a defence against a forger, only against
// a file cut short, edited, or replaced by other text.
std::string Hex16(uint64_t v) {
  char buffer[24];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(v));
  return buffer;
}
}  // namespace

std::string StateText(const std::vector<StepRecord>& steps) {
  // 21 fields: step feasible x y z roll pitch yaw y_contact y_noncontact D V A f seconds (hexadecimal
  // floats), iterations evaluations overlap_evaluations (integers), stop_reason, decision, and the
  // warning counts as w=d_floor:trust_region:non_finite; then a last line with the FNV-1a checksum of
  // every byte before it.
  std::string out = std::string(kStateHeader) + "\n";
  for (const StepRecord& s : steps) out.append(StateRecordLine(s));
  return SealStateText(std::move(out));
}

std::string StateRecordLine(const StepRecord& s) {
  const PoseMeasures& m = s.measures;
  std::string out;
  out.append(Hex(s.step_value)).append(m.feasible ? " 1" : " 0");
  for (int d = 0; d < kNumDofs; ++d) out.append(" ").append(Hex(m.pose[d]));
  for (double v : {m.y_contact_mm, m.y_noncontact_mm, m.D_mm, m.volume_mm3, m.area_mm2, m.f, s.seconds})
    out.append(" ").append(Hex(v));
  for (int v : {s.iterations, s.evaluations, m.overlap_evaluations}) out.append(" ").append(std::to_string(v));
  out.append(" ").append(StepStopName(s.stop_reason)).append(" ").append(StepDecisionName(s.decision));
  out.append(" w=");
  for (int w = 0; w < kNumWarnings; ++w) out.append(w ? ":" : "").append(std::to_string(s.warnings.count[w]));
  if (m.congruence) {
    // The congruence measures, a 22nd field: c=U:U_el:U_spring:A:p_mean:p_peak:residual:approach:τ:passes
    // (hexadecimal floats, the pass count an integer).
    const CongruenceMeasures& c = *m.congruence;
    out.append(" c=");
    for (double v : {c.energy_mm4, c.elastic_energy_mm4, c.spring_energy_mm4, c.contact_area_mm2, c.mean_penetration_mm,
                     c.peak_penetration_mm, c.load_residual_mm3, c.approach_mm, c.load_travel_mm})
      out.append(Hex(v)).append(":");
    out.append(std::to_string(c.layer_evaluations));
  }
  out.append("\n");
  return out;
}

namespace {
// "c=h:h:h:h:h:h:h:h:h:n" (StateText): nine finite hexadecimal floats and a count ≥ 0.
std::optional<CongruenceMeasures> ParseCongruenceField(const std::string& field) {
  if (field.rfind("c=", 0) != 0) return std::nullopt;
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(field.substr(2));
  while (std::getline(in, part, ':')) parts.push_back(part);
  if (parts.size() != 10) return std::nullopt;
  double v[9];
  for (int i = 0; i < 9; ++i) {
    char* end = nullptr;
    v[i] = std::strtod(parts[i].c_str(), &end);
    if (parts[i].empty() || !end || *end != '\0' || !std::isfinite(v[i])) return std::nullopt;
  }
  int passes = 0;
  const auto r = std::from_chars(parts[9].data(), parts[9].data() + parts[9].size(), passes);
  if (r.ec != std::errc() || r.ptr != parts[9].data() + parts[9].size() || passes < 0) return std::nullopt;
  CongruenceMeasures c;
  c.energy_mm4 = v[0];
  c.elastic_energy_mm4 = v[1];
  c.spring_energy_mm4 = v[2];
  c.contact_area_mm2 = v[3];
  c.mean_penetration_mm = v[4];
  c.peak_penetration_mm = v[5];
  c.load_residual_mm3 = v[6];
  c.approach_mm = v[7];
  c.load_travel_mm = v[8];
  c.layer_evaluations = passes;
  return c;
}
}  // namespace

std::string SealStateText(std::string content) {
  const std::string checksum = Hex16(Fnv1a64(content));  // of every byte before the checksum line
  content.append(kChecksumPrefix).append(checksum).append("\n");
  return content;
}

Expected<std::string> UnsealStateText(const std::string& text, const std::filesystem::path& file) {
  const auto fail = [&](std::string message) { return Error{file.string(), 0, "", std::move(message)}; };
  const std::string_view all(text);
  // The last line: "# checksum fnv1a64 <16 hex digits>\n" over every byte before it.
  if (all.empty() || all.back() != '\n') return fail("cut short (no final newline); rerun with --force instead of --resume");
  const size_t last_start = all.size() < 2 ? 0 : all.rfind('\n', all.size() - 2) + 1;
  const std::string_view last = all.substr(last_start, all.size() - 1 - last_start);
  if (last_start == 0 || last.substr(0, kChecksumPrefix.size()) != kChecksumPrefix ||
      last.size() != kChecksumPrefix.size() + 16)
    return fail("no checksum line at the end (cut short?); rerun with --force instead of --resume");
  const std::string want(last.substr(kChecksumPrefix.size()));
  if (want != Hex16(Fnv1a64(all.substr(0, last_start))))
    return fail("checksum mismatch: the file was changed or cut short; rerun with --force instead of --resume");
  return std::string(all.substr(0, last_start));
}

Expected<std::vector<StepRecord>> ParseStateText(const std::string& text, const std::filesystem::path& file) {
  const auto fail = [&](int line, std::string message) { return Error{file.string(), line, "", std::move(message)}; };
  const std::string_view all(text);
  const size_t first_end = all.find('\n');
  const std::string_view first = all.substr(0, first_end);
  if (first == kStateHeaderV1)
    return fail(1, "a run state from an older jointsynth, without a checksum, so it cannot be checked; "
                   "rerun with --force instead of --resume (the run starts again)");
  if (first != kStateHeader)
    return fail(1, "not a jointsynth run state: expected the first line '" + std::string(kStateHeader) + "'");
  Expected<std::string> content = UnsealStateText(text, file);
  if (!content.ok()) return content.error();
  const size_t last_start = content->size();

  std::vector<StepRecord> steps;
  std::istringstream in(std::string(all.substr(first_end + 1, last_start - first_end - 1)));
  std::string line;
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    std::istringstream fields(line);
    std::vector<std::string> f;
    for (std::string token; fields >> token;) f.push_back(token);
    if (f.size() < 20 || f.size() > 22)
      return Error{file.string(), line_number, "", "expected 21 fields (22 with the congruence measures), got " +
                                                       std::to_string(f.size())};
    const auto num = [&](size_t i, double* out) {
      char* end = nullptr;
      *out = std::strtod(f[i].c_str(), &end);
      return end && *end == '\0' && std::isfinite(*out);
    };
    const auto count = [&](size_t i, int* out) {
      const char* b = f[i].data();
      const char* e = b + f[i].size();
      const auto r = std::from_chars(b, e, *out);
      return r.ec == std::errc() && r.ptr == e && *out >= 0;
    };
    StepRecord s;
    PoseMeasures& m = s.measures;
    bool ok = num(0, &s.step_value) && (f[1] == "0" || f[1] == "1");
    m.feasible = f[1] == "1";
    for (int d = 0; d < kNumDofs && ok; ++d) ok = num(2 + d, &m.pose[d]);
    double* slots[] = {&m.y_contact_mm, &m.y_noncontact_mm, &m.D_mm, &m.volume_mm3, &m.area_mm2, &m.f, &s.seconds};
    for (size_t i = 0; i < 7 && ok; ++i) ok = num(8 + i, slots[i]);
    if (!ok) return Error{file.string(), line_number, "", "malformed number"};
    if (!count(15, &s.iterations) || !count(16, &s.evaluations) || !count(17, &m.overlap_evaluations))
      return Error{file.string(), line_number, "", "malformed count (expected an integer >= 0)"};
    const std::optional<StepStop> stop = ParseStepStop(f[18]);
    if (!stop) return Error{file.string(), line_number, "stop_reason", "unknown value '" + f[18] + "'"};
    const std::optional<StepDecision> decision = ParseStepDecision(f[19]);
    if (!decision) return Error{file.string(), line_number, "decision", "unknown value '" + f[19] + "'"};
    s.stop_reason = *stop;
    s.decision = *decision;
    if (f.size() >= 21) {
      std::istringstream w(f[20].rfind("w=", 0) == 0 ? f[20].substr(2) : std::string());
      bool good = f[20].rfind("w=", 0) == 0;
      for (int k = 0; k < kNumWarnings && good; ++k) {
        long long n = -1;
        char colon = ':';
        good = (k == 0 || (w >> colon && colon == ':')) && w >> n && n >= 0;
        s.warnings.count[k] = n;
      }
      if (!good || w.peek() != EOF)
        return Error{file.string(), line_number, "warnings", "expected w=N:N:N, got '" + f[20] + "'"};
    }
    m.objective = m.f;
    if (f.size() == 22) {
      std::optional<CongruenceMeasures> c = ParseCongruenceField(f[21]);
      if (!c) return Error{file.string(), line_number, "congruence", "expected c= followed by 9 numbers and a count"};
      m.objective = -c->energy_mm4;
      m.congruence = *c;
    }
    steps.push_back(std::move(s));
  }
  return steps;
}

AxisFit FitPathAxis(const Scene& scene, const std::vector<StepRecord>& steps) {
  return FitAxis(FeasibleWorldMotions(scene, steps), scene.origin_W_mm, scene.spec.anatomy);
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
  j["method"] = nlohmann::ordered_json::parse(MethodJson(ResolveMethod(scene.spec, info.kind)));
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
  // Warnings as data (voxel/base/warnings.h): totals, and one entry per step that raised any.
  WarningCounts total;
  nlohmann::ordered_json warned = nlohmann::ordered_json::array();
  for (const StepRecord& s : steps) {
    total += s.warnings;
    if (s.warnings.total() == 0) continue;
    nlohmann::ordered_json e;
    e["step"] = DofToFileUnit(scene.spec.motion.step, s.step_value);
    for (int w = 0; w < kNumWarnings; ++w) e[std::string(WarningName(Warning(w)))] = s.warnings.count[w];
    warned.push_back(e);
  }
  nlohmann::ordered_json warnings;
  for (int w = 0; w < kNumWarnings; ++w) warnings[std::string(WarningName(Warning(w)))] = total.count[w];
  warnings["per_step"] = warned;
  j["warnings"] = warnings;
  if (!info.file_hashes.empty()) {
    nlohmann::ordered_json files;
    for (const auto& [name, hash] : info.file_hashes) files[name] = {{"fnv1a64", hash}};
    j["files"] = files;
  }
  return j.dump(2) + "\n";
}

std::vector<std::pair<std::string, std::string>> RunFolderTexts(const Scene& scene, const std::vector<StepRecord>& steps,
                                                                const RunInfo& info) {
  std::vector<std::pair<std::string, std::string>> files = {
      {"scene.toml", PrintSceneToml(scene.spec)},
      {"state.txt", StateText(steps)},
      {"path.csv", PathCsv(scene.spec.motion, JointFrameOf(scene), steps)},
      {"transforms.csv", TransformsCsv(scene, steps)},
  };
  RunInfo with_hashes = info;
  with_hashes.file_hashes.clear();
  for (int k : {0, 2, 3}) with_hashes.file_hashes.emplace_back(files[k].first, RunFileHash(files[k].second));
  files.emplace_back("run.json", RunJson(scene, steps, FitPathAxis(scene, steps), with_hashes));
  return files;
}

Expected<bool> WriteRunFolder(const std::filesystem::path& dir, const Scene& scene,
                              const std::vector<StepRecord>& steps, const RunInfo& info) {
  if (Expected<bool> made = MakeOutputFolder(dir); !made.ok()) return made.error();
  for (const auto& [name, text] : RunFolderTexts(scene, steps, info)) {
    Expected<bool> ok = WriteFileAtomic(dir / name, text);
    if (!ok.ok()) return ok.error();
  }
  return true;
}

std::string WarningSummary(const std::vector<StepRecord>& steps) {
  WarningCounts total;
  int warned = 0;
  for (const StepRecord& s : steps) {
    total += s.warnings;
    warned += s.warnings.total() > 0;
  }
  if (total.total() == 0) return "";
  std::string out = "warnings:";
  const char* sep = " ";
  for (int w = 0; w < kNumWarnings; ++w) {
    if (total.count[w] == 0) continue;
    out.append(sep).append(std::to_string(total.count[w])).append(" x ").append(WarningDescription(Warning(w)));
    sep = "; ";
  }
  out.append(" (in ").append(std::to_string(warned)).append(" of ").append(std::to_string(steps.size()));
  out.append(" steps; per step in run.json)");
  return out;
}

OutputFolderRules RunFolderRules() {
  return OutputFolderRules{"path.csv", "run", true,
                           {"animation.mp4", "animation.gif", "poster.png", "plots", "index.html", "stability.json",
                            "stability.csv"}};
}

std::string RunFileHash(std::string_view bytes) { return Hex16(Fnv1a64(bytes)); }

std::optional<Error> CheckRunFolder(const std::filesystem::path& dir) {
  Expected<std::string> run_json = ReadRegularFile(dir / "run.json", kMaxStateFileBytes, "run.json");
  if (!run_json) return run_json.error();
  const nlohmann::json j = nlohmann::json::parse(*run_json, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object())
    return Error{(dir / "run.json").string(), 0, "", "is not a JSON object (cut short or edited?); rerun the run"};
  if (!j.contains("files")) return std::nullopt;  // an older run folder: nothing recorded
  const nlohmann::json& files = j["files"];
  if (!files.is_object())
    return Error{(dir / "run.json").string(), 0, "files", "expected an object of file hashes"};
  for (const char* name : {"scene.toml", "path.csv", "transforms.csv"}) {
    const std::filesystem::path file = dir / name;
    if (!files.contains(name) || !files[name].is_object() || !files[name].contains("fnv1a64") ||
        !files[name]["fnv1a64"].is_string())
      return Error{(dir / "run.json").string(), 0, std::string("files.") + name, "no hash recorded for it"};
    Expected<std::string> text = ReadRegularFile(file, kMaxStateFileBytes, "run file");
    if (!text) return text.error();
    if (RunFileHash(*text) != files[name]["fnv1a64"].get<std::string>())
      return Error{file.string(), 0, "",
                   "differs from the file this run wrote (its hash is not the one run.json records): it was "
                   "edited, replaced by another run's or cut short; rerun the simulation into a new folder"};
  }
  return std::nullopt;
}

Expected<std::vector<StepRecord>> ReadRunForResume(const std::filesystem::path& dir, const Scene& scene) {
  for (const char* name : {"scene.toml", "state.txt"})
    if (InputFileProblem(dir / name, kMaxStateFileBytes, "run file") == "no such file")
      return Error{(dir / "state.txt").string(), 0, "",
                   "nothing to resume: the folder holds no state.txt/scene.toml of an earlier run"};
  Expected<std::string> scene_read = ReadRegularFile(dir / "scene.toml", kMaxSceneFileBytes, "run's scene.toml");
  if (!scene_read) return scene_read.error();
  Expected<std::string> state_read = ReadRegularFile(dir / "state.txt", kMaxStateFileBytes, "run state file");
  if (!state_read) return state_read.error();
  const std::string& scene_text = *scene_read;
  const std::string& state = *state_read;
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
