#include "voxel/segmentation/seg_script.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "voxel/base/demand.h"
#include "voxel/support/format.h"
#include "voxel/support/input_file.h"
#include "voxel/toml/strict_toml.h"

namespace jointsynth {
namespace {

// Shortest round-trip text of a finite double, always in TOML float syntax ("2.0", "1e-05").
std::string Float(double x) {
  JOINTSYNTH_DEMAND(std::isfinite(x));
  return FormatTomlFloat(x);
}

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// The ops script's own typed getters: their messages ("expected a number") are shorter than the
// scene file's (strict_toml.h's ToReal: "expected a number, got a string (\"x\")"), and Number lets inf
// and nan through to each key's own range check.
class Reader {
 public:
  explicit Reader(std::string file) : file_{std::move(file)} {}

  [[noreturn]] void Fail(const toml::node& node, const std::string& field, const std::string& message) const {
    FailAt(file_, LineOf(node), field, message);
  }

  double Number(const toml::node& node, const std::string& field) const {
    if (node.is_floating_point()) return *node.value<double>();
    if (node.is_integer()) return static_cast<double>(*node.value<int64_t>());
    Fail(node, field, "expected a number");
  }
  int64_t Integer(const toml::node& node, const std::string& field) const {
    if (!node.is_integer()) Fail(node, field, "expected an integer");
    return *node.value<int64_t>();
  }
  std::string String(const toml::node& node, const std::string& field) const {
    if (!node.is_string()) Fail(node, field, "expected a string");
    return *node.value<std::string>();
  }
  bool Bool(const toml::node& node, const std::string& field) const {
    if (!node.is_boolean()) Fail(node, field, "expected true or false");
    return *node.value<bool>();
  }

  Structure ReadStructure(const toml::table& t, const std::string& where) const {
    Structure s;
    bool has_label = false;
    for (const auto& [key, node] : t) {
      const std::string k(key.str());
      const std::string field = where + "." + k;
      if (k == "label") {
        const int64_t l = Integer(node, field);
        if (l < 1 || l > 65535) Fail(node, field, "expected a label in 1 … 65535, got " + std::to_string(l));
        s.label = static_cast<uint16_t>(l);
        has_label = true;
      } else if (k == "name") {
        s.name = String(node, field);
      } else if (k == "color") {
        const toml::array* a = node.as_array();
        if (!a || a->size() != 3) Fail(node, field, "expected 3 numbers [r, g, b] in [0, 1]");
        for (size_t c = 0; c < 3; ++c) s.color_rgb[c] = Number(*a->get(c), field);
      } else if (k == "alpha") {
        s.alpha = Number(node, field);
      } else {
        Fail(node, field, "unknown key (expected label, name, color, alpha)");
      }
    }
    if (!has_label) Fail(t, where + ".label", "missing");
    if (s.name.empty()) s.name = "label " + std::to_string(s.label);
    if (Expected<bool> ok = ValidateStructure(s); !ok) Fail(t, where + "." + ok.error().field, ok.error().message);
    return s;
  }

  ScriptEntry ReadOp(const toml::table& t, const std::string& where,
                     const std::vector<Structure>& structures) const {
    ScriptEntry e;
    e.line = LineOf(t);
    SegmentationOp& op = e.op;
    const toml::node* tool = t.get("tool");
    if (!tool) Fail(t, where + ".tool", "missing");
    const std::string tool_name = String(*tool, where + ".tool");
    if (tool_name == "undo" || tool_name == "redo") {
      e.kind = tool_name == "undo" ? ScriptEntry::Kind::kUndo : ScriptEntry::Kind::kRedo;
      for (const auto& [key, node] : t)
        if (key.str() != "tool")
          Fail(node, where + "." + std::string(key.str()), "\"" + tool_name + "\" takes no other keys");
      return e;
    }
    if (!ParseSegTool(tool_name, &op.tool))
      Fail(*tool, where + ".tool",
           "unknown tool \"" + tool_name + "\" (expected paint, grow, grow_distance, grow_threshold, undo, redo)");
    // Keys each tool accepts.
    std::set<std::string> allowed = {"tool", "plane", "slice", "seed", "structure", "overwrite"};
    if (op.tool == SegTool::kPaint || op.tool == SegTool::kGrowDistance) allowed.insert("radius_mm");
    if (op.tool == SegTool::kGrow || op.tool == SegTool::kGrowDistance)
      allowed.insert({"deviation", "statistics", "window"});
    if (op.tool == SegTool::kGrowThreshold) allowed.insert({"lower", "upper"});

    bool has_plane = false, has_seed = false, has_structure = false;
    const toml::node* slice = nullptr;
    for (const auto& [key, node] : t) {
      const std::string k(key.str());
      const std::string field = where + "." + k;
      if (!allowed.count(k)) Fail(node, field, "not a key of tool \"" + tool_name + "\"");
      if (k == "plane") {
        const std::string p = String(node, field);
        if (!ParseSlicePlane(p, &op.plane))
          Fail(node, field, "unknown plane \"" + p + "\" (expected sagittal, coronal, axial, 3d)");
        has_plane = true;
      } else if (k == "slice") {
        slice = &node;
      } else if (k == "seed") {
        const toml::array* a = node.as_array();
        if (!a || a->size() != 3) Fail(node, field, "expected 3 integers [i, j, k]");
        for (size_t c = 0; c < 3; ++c) {
          const int64_t v = Integer(*a->get(c), field);
          if (v < 0 || v > 1'000'000) Fail(node, field, "index " + std::to_string(v) + " out of range");
          op.seed_ijk[c] = static_cast<int>(v);
        }
        has_seed = true;
      } else if (k == "structure") {
        if (node.is_integer()) {
          const int64_t l = *node.value<int64_t>();
          if (l < 1 || l > 65535) Fail(node, field, "expected a label in 1 … 65535");
          op.label = static_cast<uint16_t>(l);
        } else if (node.is_string()) {
          const std::string name = *node.value<std::string>();
          bool found = false;
          for (const Structure& s : structures)
            if (s.name == name) op.label = s.label, found = true;
          if (!found) Fail(node, field, "no structure named \"" + name + "\"");
        } else {
          Fail(node, field, "expected a label value or a structure name");
        }
        has_structure = true;
      } else if (k == "overwrite") {
        op.overwrite = Bool(node, field);
      } else if (k == "radius_mm") {
        op.radius_mm = Number(node, field);
        if (!(std::isfinite(op.radius_mm) && op.radius_mm > 0)) Fail(node, field, "expected a number > 0");
      } else if (k == "deviation") {
        op.deviation = Number(node, field);
        if (!(std::isfinite(op.deviation) && op.deviation >= 0)) Fail(node, field, "expected a number ≥ 0");
      } else if (k == "statistics") {
        const std::string s = String(node, field);
        if (!ParseGrowStatistics(s, &op.statistics))
          Fail(node, field, "unknown statistics \"" + s + "\" (expected window or marked)");
      } else if (k == "window") {
        const int64_t w = Integer(node, field);
        if (w < 0 || w > 1000) Fail(node, field, "expected 0 … 1000 voxels");
        op.window_vox = static_cast<int>(w);
      } else if (k == "lower") {
        op.lower = Number(node, field);
      } else if (k == "upper") {
        op.upper = Number(node, field);
      }
    }
    if (!has_plane) Fail(t, where + ".plane", "missing");
    if (!has_seed) Fail(t, where + ".seed", "missing");
    if (!has_structure) Fail(t, where + ".structure", "missing");
    if (op.tool == SegTool::kGrowThreshold && !(std::isfinite(op.lower) && std::isfinite(op.upper) && op.lower <= op.upper))
      Fail(t, where + ".lower", "expected finite lower ≤ upper");
    if (slice) {
      const int fixed = FixedAxis(op.plane);
      if (fixed < 0) Fail(*slice, where + ".slice", "not allowed with plane \"3d\"");
      const int64_t s = Integer(*slice, where + ".slice");
      if (s != op.seed_ijk[fixed])
        Fail(*slice, where + ".slice",
             "slice " + std::to_string(s) + " differs from the seed's index " + std::to_string(op.seed_ijk[fixed]));
    }
    return e;
  }

 private:
  TomlFile file_;
};

}  // namespace

Expected<bool> ValidateStructure(const Structure& s) {
  if (s.label == 0) return Error{"", 0, "label", "expected 1 … 65535 (0 is the background)"};
  // No control characters (found by fuzz_seg_script: a "\b" escape gave a name whose formatted
  // script did not read back).
  const bool control = std::any_of(s.name.begin(), s.name.end(),
                                   [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; });
  if (s.name.empty() || control || s.name.size() > 200)
    return Error{"", 0, "name", "expected a non-empty single-line name of at most 200 characters, without control characters"};
  for (const double c : s.color_rgb)
    if (!(c >= 0.0 && c <= 1.0)) return Error{"", 0, "color", "expected 3 numbers in [0, 1]"};
  if (!(s.alpha >= 0.0 && s.alpha <= 1.0)) return Error{"", 0, "alpha", "expected a number in [0, 1]"};
  return true;
}

Expected<SegScript> ParseSegScript(std::string_view text, const std::string& file) {
  Expected<toml::table> parsed = ParseStrictToml(text, file, "");
  if (!parsed) return parsed.error();
  const toml::table& root = *parsed;
  Reader reader(file);
  SegScript script;
  try {
    bool has_version = false;
    for (const auto& [key, node] : root) {
      const std::string k(key.str());
      if (k == "version") {
        if (reader.Integer(node, "version") != 1) reader.Fail(node, "version", "expected 1");
        has_version = true;
      } else if (k != "structure" && k != "op") {
        reader.Fail(node, k, "unknown key (expected version, structure, op)");
      }
    }
    if (!has_version) reader.Fail(root, "version", "missing (expected version = 1)");
    std::map<uint16_t, Structure> by_label;
    if (const toml::node* s = root.get("structure")) {
      const toml::array* a = s->as_array();
      if (!a || !a->is_array_of_tables()) reader.Fail(*s, "structure", "expected [[structure]] tables");
      for (size_t n = 0; n < a->size(); ++n) {
        const Structure st = reader.ReadStructure(*a->get(n)->as_table(), "structure[" + std::to_string(n) + "]");
        by_label[st.label] = st;
      }
    }
    for (auto& [label, st] : by_label) script.structures.push_back(st);
    if (script.structures.empty()) script.structures = DefaultStructures();
    if (const toml::node* o = root.get("op")) {
      const toml::array* a = o->as_array();
      if (!a || !a->is_array_of_tables()) reader.Fail(*o, "op", "expected [[op]] tables");
      for (size_t n = 0; n < a->size(); ++n)
        script.entries.push_back(
            reader.ReadOp(*a->get(n)->as_table(), "op[" + std::to_string(n) + "]", script.structures));
    }
  } catch (const InputError& e) {
    return e.error();
  }
  return script;
}

Expected<SegScript> ReadSegScript(const std::string& path) {
  Expected<std::string> text = ReadRegularFile(path, kMaxScriptFileBytes, "segmentation ops script");
  if (!text) return text.error();
  return ParseSegScript(*text, path);
}

std::string FormatStructure(const Structure& s) {
  return "\n[[structure]]\nlabel = " + std::to_string(s.label) + "\nname = " + Quote(s.name) +
         "\ncolor = [" + Float(s.color_rgb[0]) + ", " + Float(s.color_rgb[1]) + ", " +
         Float(s.color_rgb[2]) + "]\nalpha = " + Float(s.alpha) + "\n";
}

std::string FormatScriptHeader(const std::vector<Structure>& structures) {
  std::string out =
      "# jointsynth segmentation ops script; replay: jointsynth segment VOLUME --script THIS --out LABELS\n"
      "version = 1\n";
  for (const Structure& s : structures) out += FormatStructure(s);
  return out;
}

std::string FormatScriptEntry(const ScriptEntry& e) {
  if (e.kind == ScriptEntry::Kind::kUndo) return "\n[[op]]\ntool = \"undo\"\n";
  if (e.kind == ScriptEntry::Kind::kRedo) return "\n[[op]]\ntool = \"redo\"\n";
  const SegmentationOp& op = e.op;
  std::string out = "\n[[op]]\ntool = \"" + std::string(ToString(op.tool)) + "\"\nplane = \"" +
                    std::string(ToString(op.plane)) + "\"\n";
  const int fixed = FixedAxis(op.plane);
  if (fixed >= 0) out += "slice = " + std::to_string(op.seed_ijk[fixed]) + "\n";
  out += "seed = [" + std::to_string(op.seed_ijk.x()) + ", " + std::to_string(op.seed_ijk.y()) + ", " +
         std::to_string(op.seed_ijk.z()) + "]\n";
  out += "structure = " + std::to_string(op.label) + "\n";
  if (op.tool == SegTool::kPaint || op.tool == SegTool::kGrowDistance)
    out += "radius_mm = " + Float(op.radius_mm) + "\n";
  if (op.tool == SegTool::kGrow || op.tool == SegTool::kGrowDistance) {
    out += "deviation = " + Float(op.deviation) + "\n";
    out += "statistics = \"" + std::string(ToString(op.statistics)) + "\"\n";
    out += "window = " + std::to_string(op.window_vox) + "\n";
  }
  if (op.tool == SegTool::kGrowThreshold)
    out += "lower = " + Float(op.lower) + "\nupper = " + Float(op.upper) + "\n";
  out += std::string("overwrite = ") + (op.overwrite ? "true" : "false") + "\n";
  return out;
}

std::string FormatSegScript(const SegScript& script) {
  std::string out = FormatScriptHeader(script.structures);
  for (const ScriptEntry& e : script.entries) out += FormatScriptEntry(e);
  return out;
}

}  // namespace jointsynth
