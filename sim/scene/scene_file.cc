// Scene files: toml++ in, SceneSpec out; SceneSpec out as TOML or JSON (sim/scene/scene_file.h).
//
// How it is organised, so that adding a key is one small, table-like change:
//  - Each table of the file has a key list (kFrameKeys, ...). Its Reader rejects any other key up
//    front, so a misspelt key is reported as unknown rather than as a missing neighbour.
//  - Each section is one template `XxxSection(IO&, SceneSpec&)` with one line per key, e.g.
//        io.Real("v0_mm3", s.contact_volume.v0_mm3, kPositive);
//    instantiated with IO = Reader (TOML → SceneSpec, with the checks) and IO = Writer
//    (SceneSpec → an ordered JSON tree). The TOML printer and SceneToJson both print that tree, so
//    the two outputs cannot drift apart.
//  - kSections lists the sections in file order; a new section is one row there.
// Bodies and the DOF-keyed tables (initial, gradient_step, exhaustive) have hand-written read and
// write functions, because their shape depends on other keys.
//
// toml++ is compiled header-only in this file alone, and nlohmann::json is used here only.

#include "sim/scene/scene_file.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <span>
#include <sstream>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

// Debian's tomlplusplus::tomlplusplus target defines TOML_HEADER_ONLY=0 and TOML_SHARED_LIB=1 (the
// compiled libtomlplusplus.so); this file compiles the parser inline instead, so that it does not
// depend on that library's ABI. Nothing else includes toml++.
#undef TOML_SHARED_LIB
#define TOML_SHARED_LIB 0
#undef TOML_HEADER_ONLY
#define TOML_HEADER_ONLY 1
#define TOML_ENABLE_FORMATTERS 0
#include <toml++/toml.h>

#include <nlohmann/json.hpp>

#include "voxel/base/demand.h"
#include "voxel/base/toml_precheck.h"
#include "voxel/base/input_file.h"
#include "voxel/base/size_limits.h"
#include "voxel/base/format.h"

namespace jointsynth {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

constexpr std::string_view kDataVariable = "${JOINTSYNTH_DATA}";
constexpr double kOrthogonalTol = 1e-6;  // |â·b̂| for frame and anatomy directions
// A vector whose norm is this close to 1 is stored as given, so that printing a normalised vector
// and reading it back is a fixed point (dividing by a norm of 1 ± 1 ulp would change the last bits).
constexpr double kUnitNormTol = 1e-14;
constexpr double kMatrixTol = 1e-6;      // relative, for a mesh transform's rotation·scale part
constexpr double kLastRowTol = 1e-9;     // absolute, for a mesh transform's last row
constexpr long long kMaxSteps = 1000000;  // a larger [motion] range is surely a typo in `by`

// ---------------------------------------------------------------------------------------------------
// Errors and formatting.

struct Context {
  std::string file;    // for messages, as the user gave it
  fs::path base_dir;   // where relative paths resolve (absolute)
  SceneLoadOptions options;
};

[[noreturn]] void Fail(const Context& ctx, int line, std::string field, std::string message) {
  throw InputError(Error{ctx.file, line, std::move(field), std::move(message)});
}

int LineOf(const toml::node& node) { return static_cast<int>(node.source().begin.line); }
int LineOf(const toml::key& key) { return static_cast<int>(key.source().begin.line); }

/// Degrees computed from radians carry a few ulps of noise (2.5° → 2.5000000000000004°). Rounding to
/// 15 significant digits removes it, and makes print → parse → print a fixed point.
double CleanDegrees(double deg) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.15g", deg);
  return std::strtod(buf, nullptr);
}

/// A DOF's value in the file's unit (mm or degrees), cleaned for printing.
double ToFileUnit(Dof dof, double value) {
  return IsAngular(dof) ? CleanDegrees(DofToFileUnit(dof, value)) : value;
}

std::string Quote(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string Join(std::span<const std::string_view> names) {
  std::string out;
  for (const std::string_view n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

/// What a node is, for "expected ..., got <this>".
std::string Describe(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string: return "a string (" + Quote(node.as_string()->get()) + ")";
    case toml::node_type::integer: return "an integer (" + std::to_string(node.as_integer()->get()) + ")";
    case toml::node_type::floating_point: return "a float (" + FormatTomlFloat(node.as_floating_point()->get()) + ")";
    case toml::node_type::boolean: return node.as_boolean()->get() ? "a boolean (true)" : "a boolean (false)";
    case toml::node_type::array: {
      const size_t n = node.as_array()->size();
      return n == 0 ? "an empty array" : "an array of " + std::to_string(n);
    }
    case toml::node_type::table: return "a table";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

/// A derived quantity in a message (a cosine, a residual): 3 significant digits.
std::string FormatShort(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// ---------------------------------------------------------------------------------------------------
// Checks on values: a predicate and the words for what it expects ("expected a number > 0").

struct RealCheck {
  bool (*ok)(double);
  const char* expected;
};
struct IntCheck {
  bool (*ok)(long long);
  const char* expected;
};
constexpr RealCheck kAnyReal{[](double) { return true; }, "a number"};
constexpr RealCheck kPositive{[](double v) { return v > 0; }, "a number > 0"};
constexpr RealCheck kNonZero{[](double v) { return v != 0; }, "a non-zero number"};
constexpr IntCheck kAtLeastOne{[](long long v) { return v >= 1; }, "an integer >= 1"};
constexpr IntCheck kSubsamples{[](long long v) { return v >= 1 && v <= 8; }, "an integer from 1 to 8"};
constexpr RealCheck kNonNegative{[](double v) { return v >= 0; }, "a number >= 0 (0: off)"};
constexpr RealCheck kFraction{[](double v) { return v >= 0 && v < 1; }, "a number in [0, 1)"};
constexpr RealCheck kTolerance{[](double v) { return v >= 0 && v < 0.1; }, "a number in [0, 0.1)"};
constexpr RealCheck kSmoothing{[](double v) { return v >= 0.5 && v <= 4; }, "a number of voxels in [0.5, 4]"};
// Bounds against hangs and overflow: the V0 search steps at most maximum_mm / |step_mm|
// times and bisects to accuracy_mm; the optimiser iterates at most max_iterations times.
constexpr RealCheck kMaximumMm{[](double v) { return v > 0 && v <= 1000; }, "a number of mm in (0, 1000]"};
constexpr RealCheck kStepMm{[](double v) { return std::abs(v) >= 1e-4 && std::abs(v) <= 1000; },
                            "a non-zero number of mm with 1e-4 <= |step_mm| <= 1000"};
constexpr RealCheck kAccuracyMm{[](double v) { return v >= 1e-6 && v <= 10; }, "a number of mm in [1e-6, 10]"};
constexpr RealCheck kSmallPositive{[](double v) { return v >= 1e-12 && v <= 1e6; }, "a number in [1e-12, 1e6]"};
constexpr IntCheck kIterations{[](long long v) { return v >= 1 && v <= 100000; }, "an integer from 1 to 100000"};
constexpr long long kMaxVolumeSteps = 1000000;  // maximum_mm / |step_mm|
constexpr IntCheck kPerimeter{[](long long v) { return v == 6 || v == 18 || v == 26; }, "6, 18 or 26"};

enum class Need { kOptional, kRequired };

template <class E>
using Names = std::span<const std::pair<std::string_view, E>>;
constexpr std::pair<std::string_view, Method> kMethodNames[] = {{"thesis", Method::kThesis}, {"robust", Method::kRobust}};
constexpr std::pair<std::string_view, AreaModel> kAreaModelNames[] = {{"thesis", AreaModel::kThesis},
                                                                      {"smooth", AreaModel::kSmooth}};
constexpr std::pair<std::string_view, Criterion> kCriterionNames[] = {{"hamilton", Criterion::kHamilton},
                                                                      {"contact_area", Criterion::kContactArea}};
constexpr std::pair<std::string_view, AreaOver> kAreaOverNames[] = {{"static", AreaOver::kStatic},
                                                                    {"moving", AreaOver::kMoving}};

// ---------------------------------------------------------------------------------------------------
// Node → value conversions. `field` is the node's dotted path for messages.

double ToReal(const Context& ctx, const toml::node& node, const std::string& field, RealCheck check = kAnyReal) {
  double v;
  if (const auto* i = node.as_integer()) {
    v = static_cast<double>(i->get());
  } else if (const auto* f = node.as_floating_point()) {
    v = f->get();
    if (!std::isfinite(v)) Fail(ctx, LineOf(node), field, std::string("expected a finite number, got ") + Describe(node));
  } else {
    Fail(ctx, LineOf(node), field, std::string("expected ") + check.expected + ", got " + Describe(node));
  }
  if (!check.ok(v)) {
    const std::string got = node.is_integer() ? std::to_string(node.as_integer()->get()) : FormatTomlFloat(v);
    Fail(ctx, LineOf(node), field, std::string("expected ") + check.expected + ", got " + got);
  }
  return v;
}

int ToInt(const Context& ctx, const toml::node& node, const std::string& field, IntCheck check) {
  const auto* i = node.as_integer();
  if (!i) Fail(ctx, LineOf(node), field, std::string("expected ") + check.expected + ", got " + Describe(node));
  const long long v = i->get();
  if (!check.ok(v)) Fail(ctx, LineOf(node), field, std::string("expected ") + check.expected + ", got " + std::to_string(v));
  if (v > std::numeric_limits<int>::max() || v < std::numeric_limits<int>::min())
    Fail(ctx, LineOf(node), field, "expected an integer that fits in 32 bits, got " + std::to_string(v));
  return static_cast<int>(v);
}

bool ToBool(const Context& ctx, const toml::node& node, const std::string& field) {
  const auto* b = node.as_boolean();
  if (!b) Fail(ctx, LineOf(node), field, "expected true or false, got " + Describe(node));
  return b->get();
}

const std::string& ToString(const Context& ctx, const toml::node& node, const std::string& field,
                            std::string_view expected = "a string") {
  const auto* s = node.as_string();
  if (!s) Fail(ctx, LineOf(node), field, "expected " + std::string(expected) + ", got " + Describe(node));
  return s->get();
}

const toml::table& ToTable(const Context& ctx, const toml::node& node, const std::string& field,
                           std::string_view expected = "a table") {
  const auto* t = node.as_table();
  if (!t) Fail(ctx, LineOf(node), field, "expected " + std::string(expected) + ", got " + Describe(node));
  return *t;
}

const toml::array& ToArray(const Context& ctx, const toml::node& node, const std::string& field, size_t n,
                           std::string_view what) {
  const auto* a = node.as_array();
  if (!a) Fail(ctx, LineOf(node), field, "expected an array of " + std::to_string(n) + " " + std::string(what) + ", got " + Describe(node));
  if (a->size() != n)
    Fail(ctx, LineOf(node), field, "expected " + std::to_string(n) + " " + std::string(what) + ", got " + std::to_string(a->size()));
  return *a;
}

std::string Index(const std::string& field, size_t i) { return field + "[" + std::to_string(i) + "]"; }

Eigen::Vector3d ToVec3(const Context& ctx, const toml::node& node, const std::string& field, RealCheck each = kAnyReal) {
  const toml::array& a = ToArray(ctx, node, field, 3, "numbers");
  Eigen::Vector3d v;
  for (size_t i = 0; i < 3; ++i) v[static_cast<int>(i)] = ToReal(ctx, a[i], Index(field, i), each);
  return v;
}

Eigen::Vector3i ToInt3(const Context& ctx, const toml::node& node, const std::string& field, IntCheck each) {
  const toml::array& a = ToArray(ctx, node, field, 3, "integers");
  Eigen::Vector3i v;
  for (size_t i = 0; i < 3; ++i) v[static_cast<int>(i)] = ToInt(ctx, a[i], Index(field, i), each);
  return v;
}

/// A non-zero vector, normalised (left as given when already unit within kUnitNormTol).
Eigen::Vector3d ToDirection(const Context& ctx, const toml::node& node, const std::string& field) {
  Eigen::Vector3d v = ToVec3(ctx, node, field);
  const double norm = v.norm();
  if (!(norm > 0)) Fail(ctx, LineOf(node), field, "expected a non-zero direction, got [0, 0, 0]");
  if (std::abs(norm - 1.0) > kUnitNormTol) v /= norm;
  return v;
}

/// `file = "..."`: `${JOINTSYNTH_DATA}` expanded, relative paths against the scene's folder.
fs::path ToPath(const Context& ctx, const toml::node& node, const std::string& field) {
  const std::string& text = ToString(ctx, node, field, "a file path (a string)");
  if (text.empty()) Fail(ctx, LineOf(node), field, "expected a file path, got an empty string");
  // Any `${` but a leading ${JOINTSYNTH_DATA} is refused (fuzz_scene found a second variable after
  // the leading one kept as text: the printed scene, its path expanded, no longer parsed).
  const bool leading = text.starts_with(kDataVariable);
  if (text.find("${", leading ? kDataVariable.size() : 0) != std::string::npos)
    Fail(ctx, LineOf(node), field,
         "unknown variable in " + Quote(text) + "; only a leading ${JOINTSYNTH_DATA} is expanded");
  fs::path path;
  if (leading) {
    fs::path data;
    if (ctx.options.data_dir) {
      data = *ctx.options.data_dir;
    } else if (const char* env = std::getenv("JOINTSYNTH_DATA"); env && *env) {
      data = env;
    } else {
      Fail(ctx, LineOf(node), field,
           Quote(text) + " uses ${JOINTSYNTH_DATA}, which is not set; pass --data DIR or set the "
           "environment variable JOINTSYNTH_DATA to the data folder");
    }
    std::string rest = text.substr(kDataVariable.size());
    if (!rest.empty() && rest.front() != '/')
      Fail(ctx, LineOf(node), field, "expected ${JOINTSYNTH_DATA} to be followed by '/' or nothing, got " + Quote(text));
    while (!rest.empty() && rest.front() == '/') rest.erase(0, 1);
    path = fs::absolute(data) / rest;
  } else {
    path = text;
    if (path.is_relative()) path = ctx.base_dir / path;
  }
  path = path.lexically_normal();
  if (!path.has_filename() && path.has_parent_path()) path = path.parent_path();  // drop a trailing '/'
  return path;
}

// ---------------------------------------------------------------------------------------------------
// Reader: one TOML table (or an absent one), strict about its keys.

class Reader {
 public:
  static constexpr bool kReading = true;

  /// `table` may be null (an absent section: every key takes its default). `keys` lists every key the
  /// table may hold; any other is an error, raised here. `line` is reported for missing keys.
  Reader(const Context& ctx, const toml::table* table, std::string path, std::span<const std::string_view> keys, int line)
      : ctx_(ctx), table_(table), path_(std::move(path)), keys_(keys), line_(line) {
    if (!table_) return;
    // Report the first unknown key in file order (toml++ iterates in key order).
    const toml::key* first = nullptr;
    for (auto&& [key, node] : *table_) {
      if (std::find(keys_.begin(), keys_.end(), key.str()) != keys_.end()) continue;
      if (!first || LineOf(key) < LineOf(*first) ||
          (LineOf(key) == LineOf(*first) && key.source().begin.column < first->source().begin.column))
        first = &key;
    }
    if (!first) return;
    const toml::node& node = *table_->get(first->str());
    if (path_.empty() && node.is_table() && !node.as_table()->is_inline())
      Fail(ctx_, LineOf(*first), std::string(first->str()), "unknown section [" + std::string(first->str()) + "]; expected one of: " + Join(keys_));
    Fail(ctx_, LineOf(*first), Field(first->str()), "unknown key; expected one of: " + Join(keys_));
  }

  const Context& ctx() const { return ctx_; }
  const toml::table* table() const { return table_; }
  std::string Field(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }
  /// The node for `key` (which must be in the key list), or null when the file does not give it.
  const toml::node* Take(std::string_view key) const {
    JOINTSYNTH_DEMAND(std::find(keys_.begin(), keys_.end(), key) != keys_.end());
    return table_ ? table_->get(key) : nullptr;
  }
  /// The line of `key`'s value, or of the table when it is absent.
  int Line(std::string_view key) const {
    const toml::node* node = Take(key);
    return node ? LineOf(*node) : line_;
  }
  int line() const { return line_; }
  [[noreturn]] void FailKey(std::string_view key, std::string message) const {
    Fail(ctx_, Line(key), Field(key), std::move(message));
  }
  [[noreturn]] void FailMissing(std::string_view key, std::string_view expected) const {
    Fail(ctx_, line_, Field(key), "missing; expected " + std::string(expected));
  }

  // The typed keys. Writer has the same methods, so one section template serves both.
  void Real(std::string_view key, double& out, RealCheck check = kAnyReal, Need need = Need::kOptional) const {
    if (const toml::node* node = Take(key)) out = ToReal(ctx_, *node, Field(key), check);
    else if (need == Need::kRequired) FailMissing(key, check.expected);
  }
  void OptionalReal(std::string_view key, std::optional<double>& out, RealCheck check, double /*resolved*/) const {
    if (const toml::node* node = Take(key)) out = ToReal(ctx_, *node, Field(key), check);
  }
  /// A DOF's value: the file's mm or degrees in, mm or radians out.
  void DofReal(std::string_view key, double& out, Dof dof, RealCheck check = kAnyReal, Need need = Need::kOptional) const {
    if (const toml::node* node = Take(key)) out = DofFromFileUnit(dof, ToReal(ctx_, *node, Field(key), check));
    else if (need == Need::kRequired) FailMissing(key, std::string(check.expected) + (IsAngular(dof) ? " in degrees" : " in mm"));
  }
  void Integer(std::string_view key, int& out, IntCheck check, Need need = Need::kOptional) const {
    if (const toml::node* node = Take(key)) out = ToInt(ctx_, *node, Field(key), check);
    else if (need == Need::kRequired) FailMissing(key, check.expected);
  }
  void Bool(std::string_view key, bool& out) const {
    if (const toml::node* node = Take(key)) out = ToBool(ctx_, *node, Field(key));
  }
  void String(std::string_view key, std::string& out, Need need = Need::kOptional) const {
    if (const toml::node* node = Take(key)) {
      out = ToString(ctx_, *node, Field(key));
      if (out.empty()) FailKey(key, "expected a non-empty string, got \"\"");
    } else if (need == Need::kRequired) {
      FailMissing(key, "a string");
    }
  }
  template <class E>
  void Enum(std::string_view key, E& out, std::type_identity_t<Names<E>> names) const {
    const toml::node* node = Take(key);
    if (!node) return;
    std::string expected;
    for (const auto& [name, value] : names) expected += (expected.empty() ? "" : " or ") + Quote(name);
    const std::string& text = ToString(ctx_, *node, Field(key), expected);
    for (const auto& [name, value] : names)
      if (name == text) {
        out = value;
        return;
      }
    FailKey(key, "expected " + expected + ", got " + Quote(text));
  }
  void Direction(std::string_view key, Eigen::Vector3d& out) const {
    if (const toml::node* node = Take(key)) out = ToDirection(ctx_, *node, Field(key));
  }

 private:
  const Context& ctx_;
  const toml::table* table_;
  std::string path_;
  std::span<const std::string_view> keys_;
  int line_;
};

/// Calls `entry(dof, node, field)` for each key of the DOF-keyed table at `key` (initial,
/// gradient_step, exhaustive), in file order. Keys are DOF names or aliases; naming one DOF twice is
/// an error, and so is a DOF for which `refuse(dof)` returns a reason.
template <class Refuse, class Entry>
void ReadDofTable(const Reader& r, const toml::table& table, const std::string& field, Refuse refuse, Entry entry) {
  std::vector<std::pair<const toml::key*, const toml::node*>> items;
  for (auto&& [key, node] : table) items.emplace_back(&key, &node);
  std::sort(items.begin(), items.end(), [](const auto& a, const auto& b) {
    return std::pair(LineOf(*a.first), a.first->source().begin.column) <
           std::pair(LineOf(*b.first), b.first->source().begin.column);
  });
  std::map<Dof, const toml::key*> seen;
  for (const auto& [key, node] : items) {
    const std::string key_field = field + "." + std::string(key->str());
    const std::optional<Dof> dof = ParseDofName(key->str());
    if (!dof)
      Fail(r.ctx(), LineOf(*key), key_field,
           "unknown DOF; expected horizontal, vertical, depth, roll, pitch or yaw (or x, y, z, ry, rx, rz)");
    if (const auto it = seen.find(*dof); it != seen.end())
      Fail(r.ctx(), LineOf(*key), key_field,
           "names the same DOF as '" + std::string(it->second->str()) + "' (line " + std::to_string(LineOf(*it->second)) +
               "); expected each DOF once");
    seen.emplace(*dof, key);
    if (const std::string reason = refuse(*dof); !reason.empty()) Fail(r.ctx(), LineOf(*key), key_field, reason);
    entry(*dof, *node, key_field);
  }
}

/// The reason a DOF is not free (docs/method.md#fletcher-reeves-search: free = the pose minus the stepped DOF and minus y), or "".
std::string NotFreeReason(Dof dof, Dof step) {
  std::string free;
  for (int d = 0; d < kNumDofs; ++d)
    if (Dof(d) != Dof::kY && Dof(d) != step) free += (free.empty() ? "" : ", ") + std::string(DofName(Dof(d)));
  if (dof == Dof::kY)
    return "vertical is solved by the V0 search (DESIGN §6), not optimised; expected a free DOF: " + free;
  if (dof == step)
    return std::string(DofName(dof)) + " is the stepped DOF ([motion] step); expected a free DOF: " + free;
  return "";
}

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
// The sections, one line per key. Key lists first: a key must be in its table's list to be read.

constexpr std::string_view kFrameKeys[] = {"vertical", "horizontal"};
constexpr std::string_view kAnatomyKeys[] = {"superior", "anterior", "medial"};
constexpr std::string_view kMotionKeys[] = {"step", "from", "to", "by", "criterion", "area_over", "initial",
                                            "restraint_mm", "held"};
constexpr std::string_view kContactVolumeKeys[] = {"v0_mm3",     "step_mm",    "maximum_mm",
                                                   "accuracy_mm", "subsamples", "noncontact_fraction",
                                                   "model", "smoothing_vox", "volume_tolerance"};
constexpr std::string_view kContactAreaKeys[] = {"iso", "field_vox", "perimeter", "model", "smoothing_vox"};
constexpr std::string_view kOptimizerKeys[] = {"gradient_step", "line_step", "line_accuracy", "gradient_tol",
                                               "max_iterations", "scaled", "tracking", "capture_scale",
                                               "capture_samples"};
constexpr std::string_view kExhaustiveKeys[] = {"horizontal", "vertical", "depth", "roll", "pitch", "yaw",
                                                "x", "y", "z", "ry", "rx", "rz"};
constexpr std::string_view kSampleRangeKeys[] = {"min", "max", "samples"};

/// Fails unless the two directions read by `r` are orthogonal within kOrthogonalTol.
void CheckOrthogonal(const Reader& r, std::string_view a_key, const Eigen::Vector3d& a, std::string_view b_key,
                     const Eigen::Vector3d& b) {
  const double dot = a.normalized().dot(b.normalized());
  if (std::abs(dot) > kOrthogonalTol)
    r.FailKey(b_key, "not orthogonal to " + r.Field(a_key) + " (cosine " + FormatShort(dot) +
                         "); expected directions at 90 degrees (|cosine| <= 1e-6)");
}

template <class IO>
void FrameSection(IO& io, SceneSpec& s) {
  io.Direction("vertical", s.frame.vertical);
  io.Direction("horizontal", s.frame.horizontal);
  if constexpr (IO::kReading) CheckOrthogonal(io, "vertical", s.frame.vertical, "horizontal", s.frame.horizontal);
}

template <class IO>
void AnatomySection(IO& io, SceneSpec& s) {
  io.Direction("superior", s.anatomy.superior_W);
  io.Direction("anterior", s.anatomy.anterior_W);
  io.Direction("medial", s.anatomy.medial_W);
  if constexpr (IO::kReading) {
    CheckOrthogonal(io, "superior", s.anatomy.superior_W, "anterior", s.anatomy.anterior_W);
    CheckOrthogonal(io, "superior", s.anatomy.superior_W, "medial", s.anatomy.medial_W);
    CheckOrthogonal(io, "anterior", s.anatomy.anterior_W, "medial", s.anatomy.medial_W);
  }
}

void ReadStep(const Reader& r, Dof& step) {
  const toml::node* node = r.Take("step");
  if (!node) return;
  const std::string& name = ToString(r.ctx(), *node, r.Field("step"), "a DOF name");
  const std::optional<Dof> dof = ParseDofName(name);
  if (!dof)
    r.FailKey("step", "expected a DOF name (horizontal, depth, roll, pitch, yaw, or x, z, ry, rx, rz), got " + Quote(name));
  if (*dof == Dof::kY)
    r.FailKey("step", "the vertical DOF cannot be stepped: y is solved by the V0 search (DESIGN §6); expected "
                      "horizontal, depth, roll, pitch or yaw");
  step = *dof;
}

void CheckMotionRange(const Reader& r, const MotionSpec& m) {
  const std::string unit(DofUnit(m.step));
  const std::string from = FormatTomlFloat(ToFileUnit(m.step, m.from));
  const std::string to = FormatTomlFloat(ToFileUnit(m.step, m.to));
  if (m.to != m.from && ((m.to > m.from) != (m.by > 0)))
    r.FailKey("by", "by = " + FormatTomlFloat(ToFileUnit(m.step, m.by)) + " points away from to (from = " + from +
                        ", to = " + to + "); expected a " + (m.to > m.from ? "positive" : "negative") + " step");
  const double steps = std::floor((m.to - m.from) / m.by + 0.5) + 1;
  if (steps > static_cast<double>(kMaxSteps))
    r.FailKey("by", "from " + from + " to " + to + " by " + FormatTomlFloat(ToFileUnit(m.step, m.by)) + " " + unit +
                        " makes " + FormatTomlFloat(steps) + " steps; expected at most " + std::to_string(kMaxSteps));
}

/// held = ["horizontal", ...]: free DOFs, each once, at least one DOF left free; not with the thesis method.
void ReadHeld(const Reader& r, Method method, MotionSpec& m) {
  const toml::node* node = r.Take("held");
  if (!node) return;
  if (method == Method::kThesis)
    r.FailKey("held", "holding DOFs is not part of the thesis's method; remove it or use method = \"robust\"");
  const toml::array* list = node->as_array();
  if (!list) r.FailKey("held", "expected a list of DOF names such as [\"horizontal\", \"depth\"], got " + Describe(*node));
  for (const toml::node& item : *list) {
    const std::string& name = ToString(r.ctx(), item, r.Field("held"), "a DOF name");
    const std::optional<Dof> dof = ParseDofName(name);
    if (!dof) r.FailKey("held", "expected DOF names (horizontal, depth, roll, pitch, yaw, or x, z, ry, rx, rz), got " + Quote(name));
    if (const std::string reason = NotFreeReason(*dof, m.step); !reason.empty()) r.FailKey("held", reason);
    if (std::find(m.held.begin(), m.held.end(), *dof) != m.held.end())
      r.FailKey("held", Quote(name) + " is listed twice; expected each DOF once");
    m.held.push_back(*dof);
  }
  if (m.held.size() + 2 >= static_cast<size_t>(kNumDofs))
    r.FailKey("held", "holds every free DOF; expected at least one DOF left to optimise");
}

template <class IO>
void MotionSection(IO& io, SceneSpec& s) {
  MotionSpec& m = s.motion;
  if constexpr (IO::kReading) ReadStep(io, m.step);
  else io.Set("step", std::string(DofName(m.step)));
  io.DofReal("from", m.from, m.step, kAnyReal, Need::kRequired);
  io.DofReal("to", m.to, m.step, kAnyReal, Need::kRequired);
  io.DofReal("by", m.by, m.step, kNonZero, Need::kRequired);
  if constexpr (IO::kReading) {
    CheckMotionRange(io, m);
    m.value_decimals = -1;
    m.value_decimals = m.StepDecimals();  // the decimals of from and by as written
  }
  io.Enum("criterion", m.criterion, kCriterionNames);
  io.Enum("area_over", m.area_over, kAreaOverNames);
  // initial = { dof = value, ... }: any DOF, file units; every DOF when printed.
  if constexpr (IO::kReading) {
    if (const toml::node* node = io.Take("initial"))
      ReadDofTable(io, ToTable(io.ctx(), *node, io.Field("initial")), io.Field("initial"),
                   [](Dof) { return std::string(); },
                   [&](Dof dof, const toml::node& value, const std::string& field) {
                     m.initial[static_cast<int>(dof)] = DofFromFileUnit(dof, ToReal(io.ctx(), value, field));
                   });
  } else {
    Json initial = Json::object();
    for (int d = 0; d < kNumDofs; ++d) initial[std::string(DofName(Dof(d)))] = ToFileUnit(Dof(d), m.initial[d]);
    io.Set("initial", std::move(initial));
  }
  // The restraints are printed only when on, so that scenes without them print as before (and run
  // folders written before them still --resume).
  if constexpr (IO::kReading) {
    io.Real("restraint_mm", m.restraint_mm, kNonNegative);
    ReadHeld(io, s.method, m);
  } else {
    if (m.restraint_mm > 0) io.Set("restraint_mm", m.restraint_mm);
    if (!m.held.empty()) {
      Json held = Json::array();
      for (Dof dof : m.held) held.push_back(std::string(DofName(dof)));
      io.Set("held", std::move(held));
    }
  }
}

template <class IO>
void ContactVolumeSection(IO& io, SceneSpec& s) {
  io.Real("v0_mm3", s.contact_volume.v0_mm3, kPositive);
  io.OptionalReal("step_mm", s.contact_volume.step_mm, kStepMm, -0.5 * s.bodies.at(0).voxel_mm);
  io.Real("maximum_mm", s.contact_volume.maximum_mm, kMaximumMm);
  io.Real("accuracy_mm", s.contact_volume.accuracy_mm, kAccuracyMm);
  if constexpr (IO::kReading) {
    const double step_mm = s.contact_volume.step_mm ? std::abs(*s.contact_volume.step_mm) : 0.5 * s.bodies.at(0).voxel_mm;
    const double steps = s.contact_volume.maximum_mm / step_mm;
    if (steps > static_cast<double>(kMaxVolumeSteps))
      io.FailKey(s.contact_volume.step_mm ? "step_mm" : "maximum_mm",
                 "maximum_mm / |step_mm| = " + FormatDouble(s.contact_volume.maximum_mm) + " / " + FormatDouble(step_mm) +
                     " makes " + std::to_string(static_cast<long long>(std::floor(steps))) + " V0 search steps; expected at most " +
                     std::to_string(kMaxVolumeSteps));
  }
  io.Integer("subsamples", s.contact_volume.subsamples, kSubsamples);
  io.Real("noncontact_fraction", s.contact_volume.noncontact_fraction, kFraction);
  io.Enum("model", s.contact_volume.model, kAreaModelNames);
  io.Real("smoothing_vox", s.contact_volume.smoothing_vox, kSmoothing);
  io.Real("volume_tolerance", s.contact_volume.volume_tolerance, kTolerance);
}

template <class IO>
void ContactAreaSection(IO& io, SceneSpec& s) {
  io.Real("iso", s.contact_area.iso, kPositive);
  io.Real("field_vox", s.contact_area.field_vox, kPositive);
  io.Integer("perimeter", s.contact_area.perimeter, kPerimeter);
  io.Enum("model", s.contact_area.model, kAreaModelNames);
  io.Real("smoothing_vox", s.contact_area.smoothing_vox, kSmoothing);
}

template <class IO>
void OptimizerSection(IO& io, SceneSpec& s) {
  OptimizerSpec& o = s.optimizer;
  const Dof step = s.motion.step;
  // gradient_step = { dof = s_i }: free DOFs only, > 0, file units; every free DOF when printed.
  if constexpr (IO::kReading) {
    if (const toml::node* node = io.Take("gradient_step"))
      ReadDofTable(io, ToTable(io.ctx(), *node, io.Field("gradient_step")), io.Field("gradient_step"),
                   [step](Dof dof) { return NotFreeReason(dof, step); },
                   [&](Dof dof, const toml::node& value, const std::string& field) {
                     o.gradient_step[dof] = DofFromFileUnit(dof, ToReal(io.ctx(), value, field, kPositive));
                   });
  } else {
    Json steps = Json::object();
    for (int d = 0; d < kNumDofs; ++d) {
      const Dof dof = Dof(d);
      if (!NotFreeReason(dof, step).empty()) continue;
      steps[std::string(DofName(dof))] = ToFileUnit(dof, o.GradientStep(dof));
    }
    io.Set("gradient_step", std::move(steps));
  }
  io.Real("line_step", o.line_step, kPositive);
  io.Real("line_accuracy", o.line_accuracy, kSmallPositive);
  io.Real("gradient_tol", o.gradient_tol, kSmallPositive);
  io.Integer("max_iterations", o.max_iterations, kIterations);
  io.Bool("scaled", o.scaled);
  io.Bool("tracking", o.tracking);
  io.Real("capture_scale", o.capture_scale, kPositive);
  io.Integer("capture_samples", o.capture_samples, kAtLeastOne);
}

template <class IO>
void ExhaustiveSection(IO& io, SceneSpec& s) {
  // dof = { min, max, samples }: free DOFs only; a DOF left out is held at its initial value.
  if constexpr (IO::kReading) {
    const toml::table* table = io.table();
    if (!table) return;
    const Dof step = s.motion.step;
    ReadDofTable(io, *table, "exhaustive", [step](Dof dof) { return NotFreeReason(dof, step); },
                 [&](Dof dof, const toml::node& value, const std::string& field) {
                   const toml::table& t = ToTable(io.ctx(), value, field, "a table { min, max, samples }");
                   const Reader r(io.ctx(), &t, field, kSampleRangeKeys, LineOf(t));
                   SampleRange range;
                   r.DofReal("min", range.min, dof, kAnyReal, Need::kRequired);
                   r.DofReal("max", range.max, dof, kAnyReal, Need::kRequired);
                   r.Integer("samples", range.samples, kAtLeastOne, Need::kRequired);
                   const std::string min = FormatTomlFloat(ToFileUnit(dof, range.min));
                   const std::string max = FormatTomlFloat(ToFileUnit(dof, range.max));
                   if (range.max < range.min) r.FailKey("max", "expected max >= min = " + min + ", got " + max);
                   if (range.samples == 1 && range.max != range.min)
                     r.FailKey("samples", "expected samples >= 2 to cover " + min + " .. " + max +
                                              " (both ends are sampled; 1 sample needs min = max)");
                   s.exhaustive.ranges[dof] = range;
                 });
    double nodes = 1;
    std::string sizes;
    for (const auto& [dof, range] : s.exhaustive.ranges) {
      nodes *= range.samples;
      sizes += (sizes.empty() ? "" : " x ") + std::to_string(range.samples);
    }
    if (nodes > kMaxExhaustiveNodes)
      Fail(io.ctx(), LineOf(*table), "exhaustive",
           "a grid of " + sizes + " = " + FormatDouble(nodes) + " poses per step is more than the cap of " +
               FormatDouble(kMaxExhaustiveNodes) + " poses");
  } else {
    for (const auto& [dof, range] : s.exhaustive.ranges) {
      Json entry = Json::object();
      entry["min"] = ToFileUnit(dof, range.min);
      entry["max"] = ToFileUnit(dof, range.max);
      entry["samples"] = range.samples;
      io.Set(DofName(dof), std::move(entry));
    }
  }
}

// ---------------------------------------------------------------------------------------------------
// Bodies.

constexpr std::string_view kBodyKeys[] = {"name", "fixed", "voxel_mm", "shape", "labels", "mesh",
                                          "center_mm", "lattice", "origin"};
constexpr std::string_view kSourceKeys[] = {"shape", "labels", "mesh"};
constexpr std::string_view kShapeKeys[] = {"box", "sphere", "ellipsoid", "track"};
constexpr std::string_view kTrackKeys[] = {"block", "width", "depth", "length"};
constexpr std::string_view kLabelsKeys[] = {"file", "label"};
constexpr std::string_view kMeshKeys[] = {"file", "transform"};
constexpr std::string_view kTransformKeys[] = {"scale", "rotate_deg", "translate_mm", "matrix"};

ShapeSpec ReadShape(const Context& ctx, const toml::node& node, const std::string& field) {
  const toml::table& table = ToTable(ctx, node, field, "a table such as { box = [9, 9, 9] }");
  const Reader r(ctx, &table, field, kShapeKeys, LineOf(table));
  std::vector<std::string_view> given;
  for (const std::string_view key : kShapeKeys)
    if (r.Take(key)) given.push_back(key);
  if (given.empty()) Fail(ctx, LineOf(table), field, "empty; expected one of box, sphere, ellipsoid or track");
  if (given.size() > 1)
    r.FailKey(given[1], "a shape is one of box, sphere, ellipsoid or track; this one already has " + std::string(given[0]));
  ShapeSpec shape;
  const std::string_view kind = given[0];
  const toml::node& value = *r.Take(kind);
  if (kind == "box") {
    shape.kind = ShapeSpec::Kind::kBox;
    shape.size_vox = ToInt3(ctx, value, r.Field("box"), kAtLeastOne).cast<double>();
  } else if (kind == "sphere") {
    shape.kind = ShapeSpec::Kind::kSphere;
    shape.size_vox.setConstant(ToReal(ctx, value, r.Field("sphere"), kPositive));
  } else if (kind == "ellipsoid") {
    shape.kind = ShapeSpec::Kind::kEllipsoid;
    shape.size_vox = ToVec3(ctx, value, r.Field("ellipsoid"), kPositive);
  } else {
    shape.kind = ShapeSpec::Kind::kTrack;
    const std::string track_field = r.Field("track");
    const toml::table& track =
        ToTable(ctx, value, track_field, "a table { block = [nx, ny, nz], width = w, depth = k, length = L }");
    const Reader t(ctx, &track, track_field, kTrackKeys, LineOf(track));
    const toml::node* block = t.Take("block");
    if (!block) t.FailMissing("block", "3 integers [nx, ny, nz] (voxels)");
    shape.size_vox = ToInt3(ctx, *block, t.Field("block"), kAtLeastOne).cast<double>();
    t.Real("width", shape.track_width_vox, kPositive, Need::kRequired);
    t.Real("depth", shape.track_depth_vox, kPositive, Need::kRequired);
    t.Real("length", shape.track_length_vox, kPositive);  // absent: 0, the whole block
    shape.track_length_vox = shape.size_vox.x();  // default: the groove runs the whole block
    t.Real("length", shape.track_length_vox, kPositive);
    if (shape.track_length_vox > shape.size_vox.x())
      t.FailKey("length", "expected a groove no longer than the block's nx = " + FormatTomlFloat(shape.size_vox.x()) +
                              ", got " + FormatTomlFloat(shape.track_length_vox));
    // The groove must leave side walls and a floor (docs/method.md#synthetic-cases: a cube with a track).
    if (shape.track_width_vox >= shape.size_vox.z())
      t.FailKey("width", "expected a groove narrower than the block's nz = " + FormatTomlFloat(shape.size_vox.z()) +
                             ", got " + FormatTomlFloat(shape.track_width_vox));
    if (shape.track_depth_vox >= shape.size_vox.y())
      t.FailKey("depth", "expected a groove shallower than the block's ny = " + FormatTomlFloat(shape.size_vox.y()) +
                             ", got " + FormatTomlFloat(shape.track_depth_vox));
    if (shape.track_length_vox > shape.size_vox.x())
      t.FailKey("length", "expected a groove no longer than the block's nx = " + FormatTomlFloat(shape.size_vox.x()) +
                              ", got " + FormatTomlFloat(shape.track_length_vox));
  }
  return shape;
}

LabelsSource ReadLabels(const Context& ctx, const toml::node& node, const std::string& field) {
  const toml::table& table = ToTable(ctx, node, field, "a table { file = \"...\", label = 3 }");
  const Reader r(ctx, &table, field, kLabelsKeys, LineOf(table));
  LabelsSource labels;
  const toml::node* file = r.Take("file");
  if (!file) r.FailMissing("file", "the label map's path (a string)");
  labels.file = ToPath(ctx, *file, r.Field("file"));
  const toml::node* label = r.Take("label");
  if (!label) r.FailMissing("label", "a label value (integer >= 1) or a list of them");
  constexpr IntCheck kLabel{[](long long v) { return v >= 1; }, "a label value (integer >= 1; 0 is the background)"};
  if (const toml::array* list = label->as_array()) {
    if (list->empty()) r.FailKey("label", "expected at least one label value, got an empty array");
    for (size_t i = 0; i < list->size(); ++i) {
      const int value = ToInt(ctx, (*list)[i], Index(r.Field("label"), i), kLabel);
      if (std::find(labels.labels.begin(), labels.labels.end(), value) != labels.labels.end())
        Fail(ctx, LineOf((*list)[i]), Index(r.Field("label"), i), "label " + std::to_string(value) + " is listed twice");
      labels.labels.push_back(value);
    }
  } else {
    labels.labels.push_back(ToInt(ctx, *label, r.Field("label"), kLabel));
  }
  return labels;
}

/// p_W = translate + R·(scale·p_file), R = R_z(rz)·R_y(ry)·R_x(rx): rotations about the world's fixed
/// x, then y, then z axes, in degrees.
Eigen::Matrix4d TransformFromParts(double scale, const Eigen::Vector3d& rotate_deg, const Eigen::Vector3d& translate_mm) {
  const Eigen::Vector3d r = rotate_deg * (M_PI / 180.0);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(r.z(), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(r.y(), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(r.x(), Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = scale * R;
  m.topRightCorner<3, 1>() = translate_mm;
  return m;
}

Eigen::Matrix4d ReadMatrix(const Context& ctx, const toml::node& node, const std::string& field) {
  const toml::array& rows = ToArray(ctx, node, field, 4, "rows of 4 numbers");
  Eigen::Matrix4d m;
  for (size_t i = 0; i < 4; ++i) {
    const toml::array& row = ToArray(ctx, rows[i], Index(field, i), 4, "numbers");
    for (size_t j = 0; j < 4; ++j) m(int(i), int(j)) = ToReal(ctx, row[j], Index(Index(field, i), j));
  }
  const Eigen::RowVector4d last = m.row(3);
  if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > kLastRowTol)
    Fail(ctx, LineOf(rows[3]), Index(field, 3),
         "expected the last row [0, 0, 0, 1], got [" + FormatTomlFloat(last[0]) + ", " + FormatTomlFloat(last[1]) + ", " +
             FormatTomlFloat(last[2]) + ", " + FormatTomlFloat(last[3]) + "]");
  m.row(3) << 0, 0, 0, 1;
  // The upper-left 3×3 must be s·R with s > 0 and R a rotation: AᵀA = s²·I and det A > 0.
  const Eigen::Matrix3d A = m.topLeftCorner<3, 3>();
  const Eigen::Matrix3d AtA = A.transpose() * A;
  const double s2 = AtA.trace() / 3.0;
  const double off = s2 > 0 ? (AtA / s2 - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() : 1.0;
  if (!(s2 > 0) || off > kMatrixTol)
    Fail(ctx, LineOf(node), field,
         "expected the upper-left 3x3 to be a rotation times a positive scale (AᵀA = s²·I within 1e-6), but AᵀA/s² "
         "differs from I by " + FormatShort(off) + " (a shear or an unequal scale)");
  if (A.determinant() < 0)
    Fail(ctx, LineOf(node), field,
         "expected the upper-left 3x3 to be a rotation times a positive scale, got a reflection (determinant < 0)");
  return m;
}

MeshSource ReadMesh(const Context& ctx, const toml::node& node, const std::string& field) {
  const toml::table& table = ToTable(ctx, node, field, "a table { file = \"...\", transform = { ... } }");
  const Reader r(ctx, &table, field, kMeshKeys, LineOf(table));
  MeshSource mesh;
  const toml::node* file = r.Take("file");
  if (!file) r.FailMissing("file", "the mesh's path (a string)");
  mesh.file = ToPath(ctx, *file, r.Field("file"));
  const toml::node* transform_node = r.Take("transform");
  if (!transform_node) return mesh;
  const std::string tf_field = r.Field("transform");
  const toml::table& transform = ToTable(ctx, *transform_node, tf_field,
                                         "a table { scale, rotate_deg, translate_mm } or { matrix }");
  const Reader t(ctx, &transform, tf_field, kTransformKeys, LineOf(transform));
  if (const toml::node* matrix = t.Take("matrix")) {
    for (const std::string_view key : {"scale", "rotate_deg", "translate_mm"})
      if (t.Take(key))
        t.FailKey(key, "expected either matrix or scale/rotate_deg/translate_mm, not both (matrix is on line " +
                           std::to_string(LineOf(*matrix)) + ")");
    mesh.file_to_world = ReadMatrix(ctx, *matrix, t.Field("matrix"));
    return mesh;
  }
  double scale = 1.0;
  Eigen::Vector3d rotate_deg = Eigen::Vector3d::Zero(), translate_mm = Eigen::Vector3d::Zero();
  t.Real("scale", scale, kPositive);
  if (const toml::node* n = t.Take("rotate_deg")) rotate_deg = ToVec3(ctx, *n, t.Field("rotate_deg"));
  if (const toml::node* n = t.Take("translate_mm")) translate_mm = ToVec3(ctx, *n, t.Field("translate_mm"));
  mesh.file_to_world = TransformFromParts(scale, rotate_deg, translate_mm);
  return mesh;
}

BodySpec ReadBody(const Context& ctx, const toml::table& table, const std::string& path) {
  const Reader r(ctx, &table, path, kBodyKeys, LineOf(table));
  BodySpec body;
  body.line = LineOf(table);
  r.String("name", body.name, Need::kRequired);
  r.Bool("fixed", body.fixed);
  r.Real("voxel_mm", body.voxel_mm, kPositive, Need::kRequired);

  std::vector<std::string_view> given;
  for (const std::string_view key : kSourceKeys)
    if (r.Take(key)) given.push_back(key);
  if (given.empty()) Fail(ctx, body.line, path, "no source; expected exactly one of shape, labels or mesh");
  if (given.size() > 1)
    r.FailKey(given[1], "a body has exactly one of shape, labels or mesh; this one already has " + std::string(given[0]) +
                            " (line " + std::to_string(r.Line(given[0])) + ")");
  const std::string_view source = given[0];
  const toml::node& source_node = *r.Take(source);
  if (source == "shape") {
    ShapeSource shape{ReadShape(ctx, source_node, r.Field("shape"))};
    if (const toml::node* n = r.Take("center_mm")) shape.center_mm = ToVec3(ctx, *n, r.Field("center_mm"));
    if (const toml::node* n = r.Take("lattice")) shape.shape.lattice = ToInt3(ctx, *n, r.Field("lattice"), kAtLeastOne);
    // The grid's size, checked before anything is allocated (computed in double: no overflow).
    Eigen::Vector3d n_vox = shape.shape.size_vox;
    if (shape.shape.lattice) n_vox = shape.shape.lattice->cast<double>();
    else n_vox = n_vox.array().ceil();
    if (std::string problem = GridSizeProblem(n_vox.x(), n_vox.y(), n_vox.z(), kMaxBodyVoxels); !problem.empty())
      r.FailKey(shape.shape.lattice ? "lattice" : "shape", problem);
    body.source = shape;
  } else {
    for (const std::string_view key : {"center_mm", "lattice"})
      if (r.Take(key)) r.FailKey(key, "only a shape body takes " + std::string(key) + "; this body's source is " + std::string(source));
    if (source == "labels") body.source = ReadLabels(ctx, source_node, r.Field("labels"));
    else body.source = ReadMesh(ctx, source_node, r.Field("mesh"));
  }

  if (const toml::node* origin = r.Take("origin")) {
    if (body.fixed)
      r.FailKey("origin", "the fixed body takes no origin; origin is the moving body's rotation centre");
    if (const auto* text = origin->as_string()) {
      if (text->get() != "centre_of_mass")
        r.FailKey("origin", "expected \"centre_of_mass\" or [x, y, z] in mm, got " + Quote(text->get()));
    } else if (origin->is_array()) {
      body.origin_mm = ToVec3(ctx, *origin, r.Field("origin"));
    } else {
      r.FailKey("origin", "expected \"centre_of_mass\" or [x, y, z] in mm, got " + Describe(*origin));
    }
  }
  return body;
}

void ReadBodies(const Context& ctx, const Reader& top, SceneSpec& s) {
  const toml::node* node = top.Take("body");
  if (!node) top.FailMissing("body", "two [[body]] tables (one with fixed = true)");
  const toml::array* bodies = node->as_array();
  if (!bodies || !bodies->is_array_of_tables())
    Fail(ctx, LineOf(*node), "body", "expected [[body]] tables, got " + Describe(*node));
  if (bodies->size() != 2)
    Fail(ctx, LineOf((*bodies)[bodies->size() > 2 ? 2 : 0]), "body",
         "expected exactly two [[body]] tables (one fixed, one moving), got " + std::to_string(bodies->size()));
  for (size_t i = 0; i < 2; ++i) s.bodies.push_back(ReadBody(ctx, *(*bodies)[i].as_table(), Index("body", i)));

  const auto line_of = [&](size_t i, std::string_view key) {
    const toml::node* n = (*bodies)[i].as_table()->get(key);
    return n ? LineOf(*n) : s.bodies[i].line;
  };
  const BodySpec &a = s.bodies[0], &b = s.bodies[1];
  if (a.fixed && b.fixed)
    Fail(ctx, line_of(1, "fixed"), "body[1].fixed",
         "both bodies have fixed = true; expected exactly one fixed (static) body and one moving body");
  if (!a.fixed && !b.fixed)
    Fail(ctx, a.line, "body", "no body has fixed = true; expected exactly one fixed (static) body and one moving body");
  if (a.name == b.name) Fail(ctx, line_of(1, "name"), "body[1].name", Quote(b.name) + " is already body[0]'s name; expected unique names");
  if (a.voxel_mm != b.voxel_mm)
    Fail(ctx, line_of(1, "voxel_mm"), "body[1].voxel_mm",
         "expected the same voxel_mm as body[0] (" + FormatTomlFloat(a.voxel_mm) + "), got " + FormatTomlFloat(b.voxel_mm) +
             "; both bodies share one voxel size (DESIGN §2)");
}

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

// ---------------------------------------------------------------------------------------------------
// The sections in file order. A new section is one row (and its struct, key list and template).

struct SectionRow {
  std::string_view name;
  std::span<const std::string_view> keys;
  void (*read)(Reader&, SceneSpec&);
  void (*write)(Writer&, SceneSpec&);
};
const SectionRow kSections[] = {
    {"frame", kFrameKeys, &FrameSection<Reader>, &FrameSection<Writer>},
    {"anatomy", kAnatomyKeys, &AnatomySection<Reader>, &AnatomySection<Writer>},
    {"motion", kMotionKeys, &MotionSection<Reader>, &MotionSection<Writer>},
    {"contact_volume", kContactVolumeKeys, &ContactVolumeSection<Reader>, &ContactVolumeSection<Writer>},
    {"contact_area", kContactAreaKeys, &ContactAreaSection<Reader>, &ContactAreaSection<Writer>},
    {"optimizer", kOptimizerKeys, &OptimizerSection<Reader>, &OptimizerSection<Writer>},
    {"exhaustive", kExhaustiveKeys, &ExhaustiveSection<Reader>, &ExhaustiveSection<Writer>},
};

/// Top-level keys other than the sections.
template <class IO>
void TopSection(IO& io, SceneSpec& s) {
  io.Enum("method", s.method, kMethodNames);
}

std::vector<std::string_view> TopKeys() {
  std::vector<std::string_view> keys = {"version", "method", "body"};
  for (const SectionRow& row : kSections) keys.push_back(row.name);
  return keys;
}

SceneSpec ReadScene(const Context& ctx, const toml::table& root) {
  const std::vector<std::string_view> top_keys = TopKeys();
  Reader top(ctx, &root, "", top_keys, 1);
  SceneSpec s;
  s.file = ctx.file;
  const toml::node* version = top.Take("version");
  if (!version) top.FailMissing("version", "version = 1");
  if (!version->is_integer()) top.FailKey("version", "expected the integer 1, got " + Describe(*version));
  if (version->as_integer()->get() != 1)
    top.FailKey("version", "unsupported version " + std::to_string(version->as_integer()->get()) +
                               "; expected 1 (the only version this jointsynth reads)");
  TopSection(top, s);
  if (ctx.options.method) s.method = *ctx.options.method;
  s.ApplyMethodDefaults();  // before the sections, whose own keys override it
  ReadBodies(ctx, top, s);
  for (const SectionRow& row : kSections) {
    const toml::node* node = top.Take(row.name);
    const toml::table* table = node ? &ToTable(ctx, *node, std::string(row.name), "a [" + std::string(row.name) + "] table") : nullptr;
    Reader r(ctx, table, std::string(row.name), row.keys, table ? LineOf(*table) : 1);
    row.read(r, s);
  }
  return s;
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
  for (const SectionRow& row : kSections) {
    Json section = Json::object();
    Writer w(section);
    row.write(w, s);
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
  if (v.is_string()) return Quote(v.get<std::string>());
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
  while (std::getline(lines, line)) out += line.empty() ? "#\n" : "# " + line + "\n";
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
    if (const auto it = options.comments.find(path); it != options.comments.end()) out += "  # " + it->second;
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
        const std::string path = Index(key, i);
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
  return std::string(kDataVariable) + "/" + rel->generic_string();
}

Expected<SceneSpec> ParseSceneString(std::string_view toml_text, const fs::path& file_for_messages,
                                     const SceneLoadOptions& options) {
  Context ctx;
  ctx.file = file_for_messages.string();
  ctx.options = options;
  std::error_code ec;
  const fs::path folder = file_for_messages.parent_path();
  ctx.base_dir = fs::absolute(folder.empty() ? fs::path(".") : folder, ec).lexically_normal();
  if (ec) return Error{ctx.file, 0, "", "cannot resolve the scene file's folder: " + ec.message()};
  // toml++ 3.3.0 has undefined behaviour on some non-ASCII text outside strings (voxel/base/toml_precheck.h).
  if (Expected<bool> ok = PrecheckTomlText(toml_text, ctx.file); !ok) return ok.error();
  if (HasNonAscii(toml_text)) {
    try {
      (void)toml::parse(TomlAsciiStandIn(toml_text), std::string_view(ctx.file));
    } catch (const toml::parse_error& e) {
      const int line = static_cast<int>(e.source().begin.line);
      const std::string message = TomlStandInMessage(toml_text, line, e.description());
      return Error{ctx.file, line, "", message.rfind("non-ASCII", 0) == 0 ? message : "invalid TOML: " + message};
    }
  }
  try {
    toml::table root = toml::parse(toml_text, std::string_view(ctx.file));
    return ReadScene(ctx, root);
  } catch (const toml::parse_error& e) {
    return Error{ctx.file, static_cast<int>(e.source().begin.line), "", "invalid TOML: " + std::string(e.description())};
  } catch (const InputError& e) {
    return e.error();
  }
}

Expected<SceneSpec> LoadSceneFile(const fs::path& file, const SceneLoadOptions& options) {
  Expected<std::string> text = ReadRegularFile(file, kMaxSceneFileBytes, "scene file");
  if (!text) return text.error();
  return ParseSceneString(*text, file, options);
}

std::string PrintSceneToml(const SceneSpec& scene) { return EmitToml(WriteScene(scene)); }

std::string PrintSceneToml(const SceneSpec& scene, const ScenePrintOptions& options) {
  Json root = WriteScene(scene);
  if (options.data_dir) MakePathsPortable(root, *options.data_dir);
  if (!options.keys.empty()) {
    root = Prune(root, "", options.keys);
    if (root.is_null()) root = Json::object();
  }
  return EmitToml(root, options);
}

std::string SceneToJson(const SceneSpec& scene) { return WriteScene(scene).dump(2) + "\n"; }

}  // namespace jointsynth
