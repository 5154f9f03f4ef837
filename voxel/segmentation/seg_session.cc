#include "voxel/segmentation/seg_session.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "voxel/segmentation/slice_display.h"

namespace jointsynth {
namespace {

using Json = nlohmann::json;

Error RequestError(std::string field, std::string message) {
  return Error{"", 0, std::move(field), std::move(message)};
}

std::vector<Structure> Merge(std::vector<Structure> base, const Structure& s) {
  bool replaced = false;
  for (Structure& b : base)
    if (b.label == s.label) b = s, replaced = true;
  if (!replaced) base.push_back(s);
  std::sort(base.begin(), base.end(), [](const Structure& a, const Structure& b) { return a.label < b.label; });
  return base;
}

Expected<Json> ParseObject(std::string_view text) {
  Json j = Json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return RequestError("", "the body is not valid JSON");
  if (!j.is_object()) return RequestError("", "expected a JSON object");
  return j;
}

// Integer in [lo, hi] (JSON integers only; 3.0 is not an index).
Expected<int64_t> IntField(const Json& j, const char* key, int64_t lo, int64_t hi) {
  const Json& v = j.at(key);
  if (!v.is_number_integer()) return RequestError(key, "expected an integer");
  const int64_t x = v.is_number_unsigned() && v.get<uint64_t>() > static_cast<uint64_t>(INT64_MAX)
                        ? INT64_MAX
                        : v.get<int64_t>();
  if (x < lo || x > hi)
    return RequestError(key, std::to_string(x) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return x;
}

Expected<double> NumberField(const Json& j, const char* key) {
  const Json& v = j.at(key);
  if (!v.is_number()) return RequestError(key, "expected a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) return RequestError(key, "expected a finite number");
  return x;
}

Expected<std::string> StringField(const Json& j, const char* key) {
  const Json& v = j.at(key);
  if (!v.is_string()) return RequestError(key, "expected a string");
  return v.get<std::string>();
}

// Strict integer / number from query text.
bool ParseInt(const std::string& text, int64_t lo, int64_t hi, int* out) {
  if (text.empty() || text.size() > 12) return false;
  size_t used = 0;
  long long x = 0;
  try {
    x = std::stoll(text, &used);
  } catch (const std::exception&) {
    return false;
  }
  if (used != text.size() || x < lo || x > hi) return false;
  *out = static_cast<int>(x);
  return true;
}

}  // namespace

Expected<DisplaySettings> ParseDisplayRequest(std::string_view body) {
  Expected<Json> parsed = ParseObject(body);
  if (!parsed) return parsed.error();
  const Json& j = *parsed;
  DisplaySettings d;
  for (const auto& [key, value] : j.items()) {
    if (key == "colormap") {
      if (!value.is_object()) return RequestError(key, "expected an object");
      for (const auto& [k2, v2] : value.items())
        if (k2 != "kind" && k2 != "start" && k2 != "rate" && k2 != "points")
          return RequestError("colormap." + k2, "unknown key");
      const std::string kind = value.contains("kind") && value["kind"].is_string() ? value["kind"].get<std::string>() : "";
      if (kind == "ramp") {
        for (const char* k : {"start", "rate"}) {
          if (!value.contains(k)) continue;
          const Json& a = value[k];
          if (!a.is_array() || a.size() != 3) return RequestError(std::string("colormap.") + k, "expected [r, g, b]");
          for (int c = 0; c < 3; ++c) {
            if (!a[c].is_number()) return RequestError(std::string("colormap.") + k, "expected numbers");
            const double x = a[c].get<double>();
            if (!std::isfinite(x) || std::abs(x) > 1e6) return RequestError(std::string("colormap.") + k, "out of range");
            (k[0] == 's' ? d.colormap.start : d.colormap.rate)[c] = x;
          }
        }
      } else if (kind == "spline") {
        d.colormap.kind = ColorMap::Kind::kSpline;
        const Json* pts = value.contains("points") ? &value["points"] : nullptr;
        if (!pts || !pts->is_array() || pts->size() < 2 || pts->size() > 64)
          return RequestError("colormap.points", "expected 2 … 64 points [t, r, g, b]");
        for (const Json& p : *pts) {
          if (!p.is_array() || p.size() != 4) return RequestError("colormap.points", "expected [t, r, g, b]");
          ColorMap::ControlPoint cp;
          for (int c = 0; c < 4; ++c) {
            if (!p[c].is_number()) return RequestError("colormap.points", "expected numbers");
            (c == 0 ? cp.t : cp.rgb[c - 1]) = p[c].get<double>();
          }
          d.colormap.points.push_back(cp);
        }
      } else {
        return RequestError("colormap.kind", "expected \"ramp\" or \"spline\"");
      }
      if (Expected<bool> ok = ValidateColorMap(d.colormap); !ok) return ok.error();
    } else if (key == "window") {
      if (value.is_null()) continue;
      if (!value.is_array() || value.size() != 2 || !value[0].is_number() || !value[1].is_number())
        return RequestError(key, "expected [lo, hi] or null");
      d.auto_window = false;
      d.window_lo = value[0].get<double>();
      d.window_hi = value[1].get<double>();
      if (!(std::isfinite(d.window_lo) && std::isfinite(d.window_hi) && d.window_lo < d.window_hi))
        return RequestError(key, "expected finite lo < hi");
    } else if (key == "shading") {
      if (value == "constant") d.shading = Shading::kConstant;
      else if (value == "smooth") d.shading = Shading::kSmooth;
      else return RequestError(key, "expected \"constant\" or \"smooth\"");
    } else if (key == "highlight") {
      Expected<int64_t> l = IntField(j, "highlight", 0, 65535);
      if (!l) return l.error();
      d.highlight_label = static_cast<uint16_t>(*l);
    } else if (key == "highlight_gain") {
      Expected<double> g = NumberField(j, "highlight_gain");
      if (!g) return g.error();
      if (!(*g >= 0 && *g <= 1)) return RequestError(key, "expected [0, 1]");
      d.highlight_gain = *g;
    } else {
      return RequestError(key, "unknown key");
    }
  }
  return d;
}

Expected<SliceRequest> ParseSliceQuery(const std::vector<std::pair<std::string, std::string>>& params,
                                       const ImageGeometry& g) {
  SliceRequest r;
  bool has_plane = false, has_index = false;
  std::string index_text;
  for (const auto& [key, value] : params) {
    if (key == "plane") {
      if (!ParseSlicePlane(value, &r.plane) || r.plane == SlicePlane::kVolume)
        return RequestError(key, "expected sagittal, coronal or axial");
      has_plane = true;
    } else if (key == "index") {
      index_text = value;
      has_index = true;
    } else if (key == "width") {
      if (!ParseInt(value, 1, 4096, &r.width_px)) return RequestError(key, "expected 1 … 4096");
    } else if (key == "region") {
      double q[4];
      size_t pos = 0;
      for (int n = 0; n < 4; ++n) {
        const size_t comma = n < 3 ? value.find(',', pos) : value.size();
        if (comma == std::string::npos) return RequestError(key, "expected u0,v0,u1,v1");
        const std::string item = value.substr(pos, comma - pos);
        size_t used = 0;
        try {
          q[n] = std::stod(item, &used);
        } catch (const std::exception&) {
          return RequestError(key, "expected numbers");
        }
        if (item.empty() || used != item.size() || !std::isfinite(q[n])) return RequestError(key, "expected numbers");
        pos = comma + 1;
      }
      r.zoom = {SliceRegion{q[0], q[1], q[2], q[3]}};
    } else if (key != "rev") {  // rev: a cache-buster the page adds
      return RequestError(key, "unknown parameter");
    }
  }
  if (!has_plane) return RequestError("plane", "missing");
  if (!has_index) return RequestError("index", "missing");
  if (!ParseInt(index_text, 0, SliceCount(g, r.plane) - 1, &r.index))
    return RequestError("index", "expected 0 … " + std::to_string(SliceCount(g, r.plane) - 1));
  return r;
}

SegSession::SegSession(ScalarImage image, LabelImage labels, std::vector<Structure> structures)
    : image_(std::move(image)), labels_(std::move(labels)) {
  JOINTSYNTH_DEMAND(CheckCompatible(image_, labels_).ok());
  for (const Structure& s : structures) structures_ = Merge(structures_, s);
  initial_structures_ = structures_;
}

SegSession::~SegSession() {
  if (log_) std::fclose(log_);
}

Expected<bool> SegSession::CheckCompatible(const ScalarImage& image, const LabelImage& labels) {
  if (static_cast<int64_t>(image.data.size()) != image.geometry.size())
    return RequestError("image", "data size differs from its dims");
  if (labels.geometry.dims != image.geometry.dims || labels.data.size() != image.data.size())
    return RequestError("labels", "the label map's size differs from the volume's");
  return true;
}

SegScript SegSession::journal() const { return SegScript{structures_, entries_}; }

void SegSession::Journal(const ScriptEntry& entry) {
  entries_.push_back(entry);
  if (log_) {
    const std::string text = FormatScriptEntry(entry);
    std::fwrite(text.data(), 1, text.size(), log_);
    std::fflush(log_);
  }
}

void SegSession::JournalStructure(const Structure& structure) {
  structure_changes_.push_back(structure);
  if (log_) {
    const std::string text = FormatStructure(structure);
    std::fwrite(text.data(), 1, text.size(), log_);
    std::fflush(log_);
  }
}

Expected<SegmentationResult> SegSession::Apply(const SegmentationOp& op) {
  Expected<SegmentationResult> r = ApplySegmentation(image_, labels_, op);
  if (!r) return r;
  Step step{op, r->changes, {}};
  step.after.reserve(step.changes.size());
  for (const VoxelChange& c : step.changes) step.after.push_back(labels_.data[c.index]);
  undo_.push_back(std::move(step));
  redo_.clear();
  ++revision_;
  Journal(ScriptEntry{ScriptEntry::Kind::kApply, op, 0});
  return r;
}

bool SegSession::Undo() {
  Journal(ScriptEntry{ScriptEntry::Kind::kUndo, {}, 0});
  if (undo_.empty()) return false;
  Step step = std::move(undo_.back());
  undo_.pop_back();
  for (const VoxelChange& c : step.changes) labels_.data[c.index] = c.before;
  redo_.push_back(std::move(step));
  ++revision_;
  return true;
}

bool SegSession::Redo() {
  Journal(ScriptEntry{ScriptEntry::Kind::kRedo, {}, 0});
  if (redo_.empty()) return false;
  Step step = std::move(redo_.back());
  redo_.pop_back();
  for (size_t n = 0; n < step.changes.size(); ++n) labels_.data[step.changes[n].index] = step.after[n];
  undo_.push_back(std::move(step));
  ++revision_;
  return true;
}

Expected<bool> SegSession::SetStructure(const Structure& structure) {
  if (Expected<bool> ok = ValidateStructure(structure); !ok) return ok;
  structures_ = Merge(structures_, structure);
  ++revision_;
  JournalStructure(structure);
  return true;
}

Expected<bool> SegSession::Replay(const SegScript& script, const std::string& file) {
  for (size_t n = 0; n < script.entries.size(); ++n) {
    const ScriptEntry& e = script.entries[n];
    switch (e.kind) {
      case ScriptEntry::Kind::kUndo: Undo(); break;
      case ScriptEntry::Kind::kRedo: Redo(); break;
      case ScriptEntry::Kind::kApply: {
        Expected<SegmentationResult> r = Apply(e.op);
        if (!r) {
          Error err = r.error();
          err.file = file;
          err.line = e.line;
          err.field = "op[" + std::to_string(n) + "]" + (err.field.empty() ? "" : "." + err.field);
          return err;
        }
        break;
      }
    }
  }
  return true;
}

Expected<bool> SegSession::OpenOpsLog(const std::string& path, bool overwrite) {
  std::error_code ec;
  if (!overwrite && std::filesystem::exists(path, ec))
    return Error{path, 0, "", "the ops log exists; pass --force to replace it"};
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return Error{path, 0, "", "cannot open the ops log for writing"};
  if (log_) std::fclose(log_);
  log_ = f;
  // The header holds the session's structures at the start; later changes are appended.
  std::string text = FormatScriptHeader(initial_structures_);
  for (const Structure& s : structure_changes_) text += FormatStructure(s);
  for (const ScriptEntry& e : entries_) text += FormatScriptEntry(e);
  std::fwrite(text.data(), 1, text.size(), log_);
  if (std::fflush(log_) != 0) return Error{path, 0, "", "write failed"};
  return true;
}

Expected<SegmentationOp> SegSession::ParseOpRequest(std::string_view body) const {
  Expected<Json> parsed = ParseObject(body);
  if (!parsed) return parsed.error();
  const Json& j = *parsed;
  static const std::set<std::string> kKeys = {"tool", "plane", "structure", "seed", "view", "slice", "u", "v",
                                              "radius_mm", "deviation", "statistics", "window", "lower",
                                              "upper", "overwrite"};
  for (const auto& [key, value] : j.items())
    if (!kKeys.count(key)) return RequestError(key, "unknown key");
  for (const char* key : {"tool", "plane", "structure"})
    if (!j.contains(key)) return RequestError(key, "missing");

  SegmentationOp op;
  Expected<std::string> tool = StringField(j, "tool");
  if (!tool) return tool.error();
  if (!ParseSegTool(*tool, &op.tool)) return RequestError("tool", "unknown tool \"" + *tool + "\"");
  Expected<std::string> plane = StringField(j, "plane");
  if (!plane) return plane.error();
  if (!ParseSlicePlane(*plane, &op.plane)) return RequestError("plane", "unknown plane \"" + *plane + "\"");
  Expected<int64_t> label = IntField(j, "structure", 1, 65535);
  if (!label) return label.error();
  op.label = static_cast<uint16_t>(*label);

  const ImageGeometry& g = image_.geometry;
  if (j.contains("seed")) {
    if (j.contains("view") || j.contains("u") || j.contains("v") || j.contains("slice"))
      return RequestError("seed", "give either seed or view, slice, u, v");
    const Json& s = j.at("seed");
    if (!s.is_array() || s.size() != 3) return RequestError("seed", "expected [i, j, k]");
    for (int a = 0; a < 3; ++a) {
      if (!s[a].is_number_integer()) return RequestError("seed", "expected integers");
      const int64_t x = s[a].get<int64_t>();
      if (x < 0 || x >= g.dims[a]) return RequestError("seed", "index outside the volume");
      op.seed_ijk[a] = static_cast<int>(x);
    }
  } else {
    for (const char* key : {"view", "slice", "u", "v"})
      if (!j.contains(key)) return RequestError(key, "missing (or give seed)");
    Expected<std::string> view_name = StringField(j, "view");
    if (!view_name) return view_name.error();
    SlicePlane view;
    if (!ParseSlicePlane(*view_name, &view) || view == SlicePlane::kVolume)
      return RequestError("view", "expected sagittal, coronal or axial");
    const Eigen::Vector2i size = SliceSize(g, view);
    Expected<int64_t> slice = IntField(j, "slice", 0, SliceCount(g, view) - 1);
    if (!slice) return slice.error();
    Expected<int64_t> u = IntField(j, "u", 0, size.x() - 1);
    if (!u) return u.error();
    Expected<int64_t> v = IntField(j, "v", 0, size.y() - 1);
    if (!v) return v.error();
    op.seed_ijk = SliceToIndex(g, view, static_cast<int>(*slice), static_cast<int>(*u), static_cast<int>(*v));
  }
  if (j.contains("radius_mm")) {
    Expected<double> x = NumberField(j, "radius_mm");
    if (!x) return x.error();
    if (!(*x > 0 && *x <= 1000)) return RequestError("radius_mm", "expected (0, 1000] mm");
    op.radius_mm = *x;
  }
  if (j.contains("deviation")) {
    Expected<double> x = NumberField(j, "deviation");
    if (!x) return x.error();
    if (!(*x >= 0 && *x <= 1000)) return RequestError("deviation", "expected [0, 1000]");
    op.deviation = *x;
  }
  if (j.contains("statistics")) {
    Expected<std::string> s = StringField(j, "statistics");
    if (!s) return s.error();
    if (!ParseGrowStatistics(*s, &op.statistics)) return RequestError("statistics", "expected window or marked");
  }
  if (j.contains("window")) {
    Expected<int64_t> w = IntField(j, "window", 0, 1000);
    if (!w) return w.error();
    op.window_vox = static_cast<int>(*w);
  }
  for (const char* key : {"lower", "upper"}) {
    if (!j.contains(key)) continue;
    Expected<double> x = NumberField(j, key);
    if (!x) return x.error();
    (key[0] == 'l' ? op.lower : op.upper) = *x;
  }
  if (j.contains("overwrite")) {
    if (!j.at("overwrite").is_boolean()) return RequestError("overwrite", "expected true or false");
    op.overwrite = j.at("overwrite").get<bool>();
  }
  if (Expected<bool> ok = ValidateSegmentationOp(image_, labels_, op); !ok) return ok.error();
  return op;
}

Expected<Structure> SegSession::ParseStructureRequest(std::string_view body) const {
  Expected<Json> parsed = ParseObject(body);
  if (!parsed) return parsed.error();
  const Json& j = *parsed;
  for (const auto& [key, value] : j.items())
    if (key != "label" && key != "name" && key != "color" && key != "alpha") return RequestError(key, "unknown key");
  if (!j.contains("label")) return RequestError("label", "missing");
  Expected<int64_t> label = IntField(j, "label", 1, 65535);
  if (!label) return label.error();
  Structure s;
  s.label = static_cast<uint16_t>(*label);
  bool known = false;
  for (const Structure& e : structures_)
    if (e.label == s.label) s = e, known = true;
  if (j.contains("name")) {
    Expected<std::string> name = StringField(j, "name");
    if (!name) return name.error();
    s.name = *name;
  } else if (!known) {
    return RequestError("name", "missing for a new structure");
  }
  if (j.contains("color")) {
    const Json& c = j.at("color");
    if (!c.is_array() || c.size() != 3) return RequestError("color", "expected [r, g, b]");
    for (int k = 0; k < 3; ++k) {
      if (!c[k].is_number()) return RequestError("color", "expected numbers");
      s.color_rgb[k] = c[k].get<double>();
    }
  }
  if (j.contains("alpha")) {
    Expected<double> a = NumberField(j, "alpha");
    if (!a) return a.error();
    s.alpha = *a;
  }
  if (Expected<bool> ok = ValidateStructure(s); !ok) return ok.error();
  return s;
}

}  // namespace jointsynth
