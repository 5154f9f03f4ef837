#include "voxel/toml/strict_toml.h"

#include <cmath>
#include <limits>
#include <utility>

#include "voxel/base/demand.h"
#include "voxel/support/format.h"
#include "voxel/toml/toml_precheck.h"

namespace jointsynth {
namespace {

std::string Join(std::span<const std::string_view> names) {
  std::string out;
  for (const std::string_view n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

}  // namespace

Expected<toml::table> ParseStrictToml(std::string_view text, const std::string& file, std::string_view syntax_prefix) {
  if (Expected<bool> ok = PrecheckTomlText(text, file); !ok) return ok.error();
  if (HasNonAscii(text)) {
    try {
      (void)toml::parse(TomlAsciiStandIn(text), std::string_view(file));
    } catch (const toml::parse_error& e) {
      const int line = static_cast<int>(e.source().begin.line);
      const std::string message = TomlStandInMessage(text, line, e.description());
      return Error{file, line, "", message.rfind("non-ASCII", 0) == 0 ? message : std::string(syntax_prefix) + message};
    }
  }
  try {
    return toml::parse(text, std::string_view(file));
  } catch (const toml::parse_error& e) {
    return Error{file, static_cast<int>(e.source().begin.line), "", std::string(syntax_prefix) + std::string(e.description())};
  }
}

int LineOf(const toml::node& node) { return static_cast<int>(node.source().begin.line); }
int LineOf(const toml::key& key) { return static_cast<int>(key.source().begin.line); }

[[noreturn]] void FailAt(const TomlFile& file, int line, std::string field, std::string message) {
  throw InputError(Error{file.file, line, std::move(field), std::move(message)});
}

std::string DescribeNode(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string: return "a string (" + TomlQuote(node.as_string()->get()) + ")";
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

double ToReal(const TomlFile& file, const toml::node& node, const std::string& field, RealCheck check) {
  double v;
  if (const auto* i = node.as_integer()) {
    v = static_cast<double>(i->get());
  } else if (const auto* f = node.as_floating_point()) {
    v = f->get();
    if (!std::isfinite(v)) FailAt(file, LineOf(node), field, std::string("expected a finite number, got ") + DescribeNode(node));
  } else {
    FailAt(file, LineOf(node), field, std::string("expected ") + check.expected + ", got " + DescribeNode(node));
  }
  if (!check.ok(v)) {
    const std::string got = node.is_integer() ? std::to_string(node.as_integer()->get()) : FormatTomlFloat(v);
    FailAt(file, LineOf(node), field, std::string("expected ") + check.expected + ", got " + got);
  }
  return v;
}

int ToInt(const TomlFile& file, const toml::node& node, const std::string& field, IntCheck check) {
  const auto* i = node.as_integer();
  if (!i) FailAt(file, LineOf(node), field, std::string("expected ") + check.expected + ", got " + DescribeNode(node));
  const long long v = i->get();
  if (!check.ok(v)) FailAt(file, LineOf(node), field, std::string("expected ") + check.expected + ", got " + std::to_string(v));
  if (v > std::numeric_limits<int>::max() || v < std::numeric_limits<int>::min())
    FailAt(file, LineOf(node), field, "expected an integer that fits in 32 bits, got " + std::to_string(v));
  return static_cast<int>(v);
}

bool ToBool(const TomlFile& file, const toml::node& node, const std::string& field) {
  const auto* b = node.as_boolean();
  if (!b) FailAt(file, LineOf(node), field, "expected true or false, got " + DescribeNode(node));
  return b->get();
}

const std::string& ToString(const TomlFile& file, const toml::node& node, const std::string& field,
                            std::string_view expected) {
  const auto* s = node.as_string();
  if (!s) FailAt(file, LineOf(node), field, "expected " + std::string(expected) + ", got " + DescribeNode(node));
  return s->get();
}

const toml::table& ToTable(const TomlFile& file, const toml::node& node, const std::string& field,
                           std::string_view expected) {
  const auto* t = node.as_table();
  if (!t) FailAt(file, LineOf(node), field, "expected " + std::string(expected) + ", got " + DescribeNode(node));
  return *t;
}

const toml::array& ToArray(const TomlFile& file, const toml::node& node, const std::string& field, size_t n,
                           std::string_view what) {
  const auto* a = node.as_array();
  if (!a)
    FailAt(file, LineOf(node), field,
           "expected an array of " + std::to_string(n) + " " + std::string(what) + ", got " + DescribeNode(node));
  if (a->size() != n)
    FailAt(file, LineOf(node), field,
           "expected " + std::to_string(n) + " " + std::string(what) + ", got " + std::to_string(a->size()));
  return *a;
}

Eigen::Vector3d ToVec3(const TomlFile& file, const toml::node& node, const std::string& field, RealCheck each) {
  const toml::array& a = ToArray(file, node, field, 3, "numbers");
  Eigen::Vector3d v;
  for (size_t i = 0; i < 3; ++i) v[static_cast<int>(i)] = ToReal(file, a[i], IndexField(field, i), each);
  return v;
}

Eigen::Vector3i ToInt3(const TomlFile& file, const toml::node& node, const std::string& field, IntCheck each) {
  const toml::array& a = ToArray(file, node, field, 3, "integers");
  Eigen::Vector3i v;
  for (size_t i = 0; i < 3; ++i) v[static_cast<int>(i)] = ToInt(file, a[i], IndexField(field, i), each);
  return v;
}

StrictTable::StrictTable(const TomlFile& file, const toml::table* table, std::string path,
                         std::span<const std::string_view> keys, int line)
    : file_(file), table_(table), path_(std::move(path)), keys_(keys), line_(line) {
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
    FailAt(file_, LineOf(*first), std::string(first->str()),
           "unknown section [" + std::string(first->str()) + "]; expected one of: " + Join(keys_));
  FailAt(file_, LineOf(*first), Field(first->str()), "unknown key; expected one of: " + Join(keys_));
}

std::string StrictTable::Field(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

const toml::node* StrictTable::Take(std::string_view key) const {
  JOINTSYNTH_DEMAND(std::find(keys_.begin(), keys_.end(), key) != keys_.end());
  return table_ ? table_->get(key) : nullptr;
}

int StrictTable::Line(std::string_view key) const {
  const toml::node* node = Take(key);
  return node ? LineOf(*node) : line_;
}

void StrictTable::FailKey(std::string_view key, std::string message) const {
  FailAt(file_, Line(key), Field(key), std::move(message));
}

void StrictTable::FailMissing(std::string_view key, std::string_view expected) const {
  FailAt(file_, line_, Field(key), "missing; expected " + std::string(expected));
}

void StrictTable::Real(std::string_view key, double& out, RealCheck check, Need need) const {
  if (const toml::node* node = Take(key)) out = ToReal(file_, *node, Field(key), check);
  else if (need == Need::kRequired) FailMissing(key, check.expected);
}

void StrictTable::Integer(std::string_view key, int& out, IntCheck check, Need need) const {
  if (const toml::node* node = Take(key)) out = ToInt(file_, *node, Field(key), check);
  else if (need == Need::kRequired) FailMissing(key, check.expected);
}

void StrictTable::Bool(std::string_view key, bool& out) const {
  if (const toml::node* node = Take(key)) out = ToBool(file_, *node, Field(key));
}

void StrictTable::String(std::string_view key, std::string& out, Need need) const {
  if (const toml::node* node = Take(key)) {
    out = ToString(file_, *node, Field(key));
    if (out.empty()) FailKey(key, "expected a non-empty string, got \"\"");
  } else if (need == Need::kRequired) {
    FailMissing(key, "a string");
  }
}

}  // namespace jointsynth
