// Scene files, writing: SceneSpec out as an ordered JSON tree (the sections of
// scene_file_sections.h, shared with the reader), printed as TOML or as JSON.

#include <algorithm>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/scene/scene_file.h"
#include "sim/scene/scene_file_sections.h"
#include "voxel/base/demand.h"
#include "voxel/support/format.h"

namespace jointsynth::scene_file {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

// ---------------------------------------------------------------------------------------------------
// Writer: SceneSpec → an ordered JSON object, with Reader's method names.

class Writer {
 public:
  static constexpr bool kReading = false;
  explicit Writer(Json& out) : out_(out) {}

  void Real(std::string_view key, double& v, RealCheck = kAnyReal, Need = Need::kOptional) { Set(key, v); }
  void OptionalReal(std::string_view key, std::optional<double>& v, RealCheck, double resolved) {
    Set(key, v.value_or(resolved));
  }
  void DofReal(std::string_view key, double& v, Dof dof, RealCheck = kAnyReal, Need = Need::kOptional) {
    Set(key, ToFileUnit(dof, v));
  }
  void Integer(std::string_view key, int& v, IntCheck, Need = Need::kOptional) { Set(key, v); }
  void Bool(std::string_view key, bool& v) { Set(key, v); }
  void String(std::string_view key, std::string& v, Need = Need::kOptional) { Set(key, v); }
  template <class E>
  void Enum(std::string_view key, E& v, std::type_identity_t<Names<E>> names) {
    for (const auto& [name, value] : names)
      if (value == v) return Set(key, std::string(name));
    JOINTSYNTH_DEMAND(false);  // an enum value without a name
  }
  void Direction(std::string_view key, Eigen::Vector3d& v) { Set(key, Vec3(v)); }

  template <class T>
  void Set(std::string_view key, T&& value) {
    out_[std::string(key)] = std::forward<T>(value);
  }
  static Json Vec3(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }
  static Json Int3(const Eigen::Vector3i& v) { return Json::array({v.x(), v.y(), v.z()}); }

 private:
  Json& out_;
};

// ---------------------------------------------------------------------------------------------------
// The sections' hand-written keys (scene_file_sections.h).

void StepKey(Writer& w, Dof& step) { w.Set("step", std::string(DofName(step))); }

void InitialKey(Writer& w, MotionSpec& m) {
  Json initial = Json::object();
  for (int d = 0; d < kNumDofs; ++d) initial[std::string(DofName(Dof(d)))] = ToFileUnit(Dof(d), m.initial[d]);
  w.Set("initial", std::move(initial));
}

void RestraintKeys(Writer& w, Method /*method*/, MotionSpec& m) {
  if (m.restraint_mm > 0) w.Set("restraint_mm", m.restraint_mm);
  if (!m.held.empty()) {
    Json held = Json::array();
    for (Dof dof : m.held) held.push_back(std::string(DofName(dof)));
    w.Set("held", std::move(held));
  }
}

void GradientStepKey(Writer& w, OptimizerSpec& o, Dof step) {
  Json steps = Json::object();
  for (int d = 0; d < kNumDofs; ++d) {
    const Dof dof = Dof(d);
    if (!NotFreeReason(dof, step).empty()) continue;
    steps[std::string(DofName(dof))] = ToFileUnit(dof, o.GradientStep(dof));
  }
  w.Set("gradient_step", std::move(steps));
}

void ExhaustiveRanges(Writer& w, SceneSpec& s) {
  for (const auto& [dof, range] : s.exhaustive.ranges) {
    Json entry = Json::object();
    entry["min"] = ToFileUnit(dof, range.min);
    entry["max"] = ToFileUnit(dof, range.max);
    entry["samples"] = range.samples;
    w.Set(DofName(dof), std::move(entry));
  }
}

namespace {

Json WriteBody(const BodySpec& body) {
  Json j = Json::object();
  j["name"] = body.name;
  j["fixed"] = body.fixed;
  j["voxel_mm"] = body.voxel_mm;
  if (const auto* shape = std::get_if<ShapeSource>(&body.source)) {
    const ShapeSpec& sh = shape->shape;
    Json spec = Json::object();
    switch (sh.kind) {
      case ShapeSpec::Kind::kBox: spec["box"] = Writer::Int3(sh.size_vox.array().round().cast<int>()); break;
      case ShapeSpec::Kind::kSphere: spec["sphere"] = sh.size_vox.x(); break;
      case ShapeSpec::Kind::kEllipsoid: spec["ellipsoid"] = Writer::Vec3(sh.size_vox); break;
      case ShapeSpec::Kind::kTrack: {
        Json track = Json::object();
        track["block"] = Writer::Int3(sh.size_vox.array().round().cast<int>());
        track["width"] = sh.track_width_vox;
        track["depth"] = sh.track_depth_vox;
        track["length"] = sh.track_length_vox > 0 ? sh.track_length_vox : sh.size_vox.x();  // 0: the whole block
        track["length"] = sh.track_length_vox;
        spec["track"] = std::move(track);
        break;
      }
    }
    j["shape"] = std::move(spec);
    j["center_mm"] = Writer::Vec3(shape->center_mm);
    j["lattice"] = Writer::Int3(DefaultLattice(sh));
  } else if (const auto* labels = std::get_if<LabelsSource>(&body.source)) {
    Json spec = Json::object();
    spec["file"] = labels->file.string();
    spec["label"] = labels->labels;
    j["labels"] = std::move(spec);
  } else {
    const auto& mesh = std::get<MeshSource>(body.source);
    Json matrix = Json::array();
    for (int i = 0; i < 4; ++i)
      matrix.push_back(Json::array({mesh.file_to_world(i, 0), mesh.file_to_world(i, 1), mesh.file_to_world(i, 2),
                                    mesh.file_to_world(i, 3)}));
    Json spec = Json::object();
    spec["file"] = mesh.file.string();
    spec["transform"] = Json::object({{"matrix", std::move(matrix)}});
    j["mesh"] = std::move(spec);
  }
  if (!body.fixed) j["origin"] = body.origin_mm ? Writer::Vec3(*body.origin_mm) : Json("centre_of_mass");
  return j;
}

/// −0.0 (e.g. from the default medial = −x) prints as 0.0.
void ClearNegativeZeros(Json& j) {
  if (j.is_structured()) {
    for (Json& child : j) ClearNegativeZeros(child);
  } else if (j.is_number_float() && j.get<double>() == 0.0) {
    j = 0.0;
  }
}

Json WriteScene(const SceneSpec& scene) {
  SceneSpec s = scene;  // the section templates take a mutable spec (the Reader fills it)
  Json root = Json::object();
  root["version"] = s.version;
  Writer top(root);
  TopSection(top, s);
  Json bodies = Json::array();
  for (const BodySpec& body : s.bodies) bodies.push_back(WriteBody(body));
  root["body"] = std::move(bodies);
  for (const SectionRow<Writer>& row : kSections<Writer>) {
    Json section = Json::object();
    Writer w(section);
    row.run(w, s);
    root[std::string(row.name)] = std::move(section);
  }
  ClearNegativeZeros(root);
  return root;
}

// ---------------------------------------------------------------------------------------------------
// TOML text from the JSON tree: top-level scalars, then [section]s and [[array]]s; deeper tables inline.

std::string InlineToml(const Json& v) {
  if (v.is_object()) {
    if (v.empty()) return "{}";
    std::string out = "{ ";
    bool first = true;
    for (const auto& [key, value] : v.items()) {
      out += (first ? "" : ", ") + key + " = " + InlineToml(value);
      first = false;
    }
    return out + " }";
  }
  if (v.is_array()) {
    std::string out = "[";
    for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + InlineToml(v[i]);
    return out + "]";
  }
  if (v.is_string()) return TomlQuote(v.get<std::string>());
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number_float()) return FormatTomlFloat(v.get<double>());
  JOINTSYNTH_DEMAND(false);  // null never appears in a scene
  return "";
}

bool IsTableArray(const Json& v) {
  return v.is_array() && !v.empty() && std::all_of(v.begin(), v.end(), [](const Json& e) { return e.is_object(); });
}

/// Whether `path` (dotted, without indices) or a table above it is among `keys`.
bool Selected(const std::string& path, const std::vector<std::string>& keys) {
  for (const std::string& k : keys)
    if (path == k || (path.size() > k.size() && path.compare(0, k.size(), k) == 0 && path[k.size()] == '.')) return true;
  return false;
}

/// `v` (at `path`) keeping only the selected keys; null when nothing in it is selected.
Json Prune(const Json& v, const std::string& path, const std::vector<std::string>& keys) {
  if (!path.empty() && Selected(path, keys)) return v;
  if (v.is_object()) {
    Json out = Json::object();
    for (const auto& [key, value] : v.items()) {
      Json child = Prune(value, path.empty() ? key : path + "." + key, keys);
      if (!child.is_null()) out[key] = std::move(child);
    }
    return out.empty() ? Json() : out;
  }
  if (IsTableArray(v)) {
    Json out = Json::array();
    bool any = false;
    for (const Json& element : v) {
      Json child = Prune(element, path, keys);
      any = any || !child.is_null();
      out.push_back(child.is_null() ? Json::object() : std::move(child));
    }
    return any ? out : Json();
  }
  return Json();
}

void MakePathsPortable(Json& root, const fs::path& data_dir) {
  if (!root.contains("body")) return;
  for (Json& body : root["body"])
    for (const char* source : {"mesh", "labels"})
      if (body.contains(source) && body[source].contains("file"))
        body[source]["file"] = PortableScenePath(body[source]["file"].get<std::string>(), data_dir);
}

void AppendCommentLines(std::string& out, const std::string& text) {
  std::string line;
  std::istringstream lines(text);
  while (std::getline(lines, line)) out += line.empty() ? "#\n" : "# " + TomlCommentText(line) + "\n";
}

std::string EmitToml(const Json& root, const ScenePrintOptions& options = {}) {
  // The text depends on the scene's content only (not on how its path was spelled), so that a run
  // folder's scene.toml can be compared with a fresh print.
  std::string out;
  if (options.header.empty()) {
    out = "# A jointsynth scene, fully resolved: every key, defaults included; absolute paths.\n"
          "# Lengths mm, angles degrees; [motion] from/to/by, initial and the DOF tables use each DOF's unit.\n";
  } else {
    for (const std::string& line : options.header) AppendCommentLines(out, line.empty() ? std::string("\n") : line);
  }
  const auto line = [&](const std::string& path, const std::string& key, const Json& value) {
    out += key + " = " + InlineToml(value);
    if (const auto it = options.comments.find(path); it != options.comments.end()) out += "  # " + TomlCommentText(it->second);
    out += "\n";
  };
  const auto section_comment = [&](const std::string& path) {
    if (const auto it = options.comments.find(path); it != options.comments.end()) AppendCommentLines(out, it->second);
  };
  for (const auto& [key, value] : root.items())
    if (!value.is_object() && !IsTableArray(value)) line(key, key, value);
  const auto members = [&](const std::string& path, const Json& table) {
    for (const auto& [key, value] : table.items()) line(path + "." + key, key, value);
  };
  for (const auto& [key, value] : root.items()) {
    if (value.is_object()) {
      out += "\n";
      section_comment(key);
      out += "[" + key + "]\n";
      members(key, value);
    } else if (IsTableArray(value)) {
      for (size_t i = 0; i < value.size(); ++i) {
        const std::string path = IndexField(key, i);
        out += "\n";
        section_comment(path);
        out += "[[" + key + "]]\n";
        members(path, value[i]);
      }
    }
  }
  return out;
}

}  // namespace

}  // namespace jointsynth::scene_file

namespace jointsynth {

namespace fs = std::filesystem;
using scene_file::Json;

std::string PortableScenePath(const fs::path& file, const fs::path& data_dir) {
  std::error_code ec;
  const auto under = [](const fs::path& f, const fs::path& d) -> std::optional<fs::path> {
    const fs::path rel = f.lexically_relative(d);
    if (rel.empty() || *rel.begin() == "..") return std::nullopt;
    return rel;
  };
  const fs::path f = fs::absolute(file, ec).lexically_normal();
  const fs::path d = fs::absolute(data_dir, ec).lexically_normal();
  std::optional<fs::path> rel = under(f, d);
  if (!rel) {  // the same folder reached through a link
    const fs::path fc = fs::weakly_canonical(f, ec), dc = fs::weakly_canonical(d, ec);
    if (!ec) rel = under(fc, dc);
  }
  if (!rel || *rel == ".") return file.string();
  return std::string(scene_file::kDataVariable) + "/" + rel->generic_string();
}

std::string PrintSceneToml(const SceneSpec& scene) { return scene_file::EmitToml(scene_file::WriteScene(scene)); }

std::string PrintSceneToml(const SceneSpec& scene, const ScenePrintOptions& options) {
  Json root = scene_file::WriteScene(scene);
  if (options.data_dir) scene_file::MakePathsPortable(root, *options.data_dir);
  if (!options.keys.empty()) {
    root = scene_file::Prune(root, "", options.keys);
    if (root.is_null()) root = Json::object();
  }
  return scene_file::EmitToml(root, options);
}

std::string SceneToJson(const SceneSpec& scene) { return scene_file::WriteScene(scene).dump(2) + "\n"; }

}  // namespace jointsynth
