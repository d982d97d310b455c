#include "felis/node/params.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

namespace felis::node {

// ---------------------------------------------------------------------------------------------
// Range

bool Range::contains(double v) const {
  if (std::isnan(v)) return false;
  const bool above_min = min_open ? v > min : v >= min;
  const bool below_max = max_open ? v < max : v <= max;
  return above_min && below_max;
}

bool Range::is_unbounded() const {
  return std::isinf(min) && min < 0 && std::isinf(max) && max > 0;
}

std::string Range::to_string() const {
  const char open = (min_open || std::isinf(min)) ? '(' : '[';
  const char close = (max_open || std::isinf(max)) ? ')' : ']';
  return fmt::format("{}{}, {}{}", open, min, max, close);
}

std::string_view to_string(ParamType type) {
  switch (type) {
    case ParamType::kDouble: return "double";
    case ParamType::kInt: return "int";
    case ParamType::kBool: return "bool";
    case ParamType::kString: return "string";
    case ParamType::kDoubleList: return "double list";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// Helpers shared by declaration checks, loading and formatting.

namespace {

constexpr std::size_t kMaxQuoted = 60;  // longer strings are cut in error messages

// "abc" with quotes, backslashes and control characters escaped; long strings shortened.
std::string quote_string(std::string_view s) {
  std::string out = "\"";
  const bool cut = s.size() > kMaxQuoted;
  if (cut) s = s.substr(0, kMaxQuoted);
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (u < 0x20 || u == 0x7f) {
          out += fmt::format("\\x{:02x}", u);
        } else {
          out += c;
        }
    }
  }
  out += cut ? "\"..." : "\"";
  return out;
}

bool valid_segment(std::string_view seg) {
  if (seg.empty()) return false;
  return std::all_of(seg.begin(), seg.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           c == '_' || c == '-';
  });
}

bool valid_key(std::string_view key) {
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    if (!valid_segment(key.substr(start, dot - start))) return false;
    if (dot == std::string_view::npos) return true;
    start = dot + 1;
  }
}

bool starts_with_group(std::string_view key, std::string_view group) {
  return key.size() > group.size() && key.substr(0, group.size()) == group &&
         key[group.size()] == '.';
}

// Optimal string alignment distance (Levenshtein plus adjacent transpositions).
std::size_t edit_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size();
  const std::size_t m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
}

std::string_view last_segment(std::string_view key) {
  const std::size_t dot = key.rfind('.');
  return dot == std::string_view::npos ? key : key.substr(dot + 1);
}

// --- YAML 1.2 core schema scalar resolution ---------------------------------------------------

enum class ScalarKind { kInt, kDouble, kBool, kString };

bool all_of_class(std::string_view s, bool (*pred)(char)) {
  return !s.empty() && std::all_of(s.begin(), s.end(), pred);
}
bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_hex(char c) { return is_digit(c) || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F'); }
bool is_oct(char c) { return c >= '0' && c <= '7'; }

bool is_int_text(std::string_view s) {
  if (s.starts_with("0x")) return all_of_class(s.substr(2), is_hex);
  if (s.starts_with("0o")) return all_of_class(s.substr(2), is_oct);
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) s.remove_prefix(1);
  return all_of_class(s, is_digit);
}

bool is_special_float(std::string_view s) {
  if (s == ".nan" || s == ".NaN" || s == ".NAN") return true;
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) s.remove_prefix(1);
  return s == ".inf" || s == ".Inf" || s == ".INF";
}

// [-+]? ( \. [0-9]+ | [0-9]+ ( \. [0-9]* )? ) ( [eE] [-+]? [0-9]+ )?
bool is_float_text(std::string_view s) {
  if (is_special_float(s)) return true;
  std::size_t i = 0;
  if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
  std::size_t int_digits = 0;
  while (i < s.size() && is_digit(s[i])) ++i, ++int_digits;
  std::size_t frac_digits = 0;
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && is_digit(s[i])) ++i, ++frac_digits;
  }
  if (int_digits == 0 && frac_digits == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
    std::size_t exp_digits = 0;
    while (i < s.size() && is_digit(s[i])) ++i, ++exp_digits;
    if (exp_digits == 0) return false;
  }
  return i == s.size();
}

bool is_bool_text(std::string_view s) {
  return s == "true" || s == "True" || s == "TRUE" || s == "false" || s == "False" ||
         s == "FALSE";
}

ScalarKind classify(const YAML::Node& v) {
  const std::string& tag = v.Tag();
  const std::string& s = v.Scalar();
  // "?" marks a plain scalar; explicit core tags resolve by content too. Quoted scalars ("!")
  // and any other tag are strings.
  const bool resolve = tag == "?" || tag == "tag:yaml.org,2002:int" ||
                       tag == "tag:yaml.org,2002:float" || tag == "tag:yaml.org,2002:bool";
  if (!resolve) return ScalarKind::kString;
  if (is_int_text(s)) return ScalarKind::kInt;
  if (is_float_text(s)) return ScalarKind::kDouble;
  if (is_bool_text(s)) return ScalarKind::kBool;
  return ScalarKind::kString;
}

// "int 5", "double 1.5", "bool true", "string \"abc\"", "null", "map", "sequence".
std::string describe_node(const YAML::Node& v) {
  switch (v.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined: return "null";
    case YAML::NodeType::Map: return "map";
    case YAML::NodeType::Sequence: return "sequence";
    case YAML::NodeType::Scalar: break;
  }
  switch (classify(v)) {
    case ScalarKind::kInt: return "int " + v.Scalar();
    case ScalarKind::kDouble: return "double " + v.Scalar();
    case ScalarKind::kBool: return "bool " + v.Scalar();
    case ScalarKind::kString: return "string " + quote_string(v.Scalar());
  }
  return "?";
}

// Parses text already known to match is_int_text; false on int64 overflow.
bool parse_int(std::string_view s, std::int64_t& out) {
  int base = 10;
  if (s.starts_with("0x")) {
    base = 16;
    s.remove_prefix(2);
  } else if (s.starts_with("0o")) {
    base = 8;
    s.remove_prefix(2);
  } else if (s.starts_with("+")) {
    s.remove_prefix(1);
  }
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out, base);
  return ec == std::errc() && ptr == s.data() + s.size();
}

// Parses text matching is_int_text or is_float_text. Overflow gives +-inf.
double parse_double(std::string_view s) {
  if (is_special_float(s)) {
    if (s.find("nan") != std::string_view::npos || s.find("NaN") != std::string_view::npos ||
        s.find("NAN") != std::string_view::npos) {
      return std::numeric_limits<double>::quiet_NaN();
    }
    return s[0] == '-' ? -std::numeric_limits<double>::infinity()
                       : std::numeric_limits<double>::infinity();
  }
  if (is_int_text(s) && (s.starts_with("0x") || s.starts_with("0o"))) {
    std::int64_t i = 0;
    if (parse_int(s, i)) return static_cast<double>(i);
    return std::numeric_limits<double>::infinity();
  }
  const bool negative = s.starts_with("-");
  if (s.starts_with("+") || negative) s.remove_prefix(1);
  double out = 0.0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  if (ec == std::errc::result_out_of_range) {
    // Overflow or underflow: from_chars leaves `out` untouched; decide by the exponent sign.
    const std::size_t e = s.find_first_of("eE");
    const bool tiny = e != std::string_view::npos && s.substr(e + 1).starts_with("-");
    out = tiny ? 0.0 : std::numeric_limits<double>::infinity();
  }
  return negative ? -out : out;
}

// Shortest round-trip text, with a decimal point so that a double reads as one ("1.0").
std::string format_double(double v) {
  std::string s = fmt::format("{}", v);
  if (std::isfinite(v) && s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string format_list(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i > 0) out += ", ";
    out += format_double(v[i]);
  }
  return out + "]";
}

std::string type_name(const ParamSpec& spec) {
  if (spec.type == ParamType::kDoubleList) {
    return spec.size ? fmt::format("double[{}]", *spec.size) : "double[]";
  }
  return std::string(to_string(spec.type));
}

std::string join(const std::vector<std::string>& items, std::string_view sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += sep;
    out += items[i];
  }
  return out;
}

}  // namespace

std::string format_value(const ParamValue& value) {
  struct Visitor {
    std::string operator()(double v) const { return format_double(v); }
    std::string operator()(std::int64_t v) const { return fmt::format("{}", v); }
    std::string operator()(bool v) const { return v ? "true" : "false"; }
    std::string operator()(const std::string& v) const { return quote_string(v); }
    std::string operator()(const std::vector<double>& v) const { return format_list(v); }
  };
  return std::visit(Visitor{}, value);
}

// ---------------------------------------------------------------------------------------------
// ParamSchema

ParamSchema::ParamSchema(std::string node_name) : node_name_(std::move(node_name)) {
  if (node_name_.empty()) throw std::invalid_argument("ParamSchema: empty node name");
}

const ParamSpec* ParamSchema::find(std::string_view key) const {
  for (const ParamSpec& s : specs_) {
    if (s.key == key) return &s;
  }
  return nullptr;
}

bool ParamSchema::is_group(std::string_view prefix) const {
  return std::any_of(specs_.begin(), specs_.end(),
                     [&](const ParamSpec& s) { return starts_with_group(s.key, prefix); });
}

ParamSchema& ParamSchema::add(ParamSpec spec) {
  const auto fail = [&](std::string_view why) {
    throw std::invalid_argument(
        fmt::format("ParamSchema '{}': parameter '{}': {}", node_name_, spec.key, why));
  };
  if (!valid_key(spec.key)) fail("invalid key (dot-separated segments of [A-Za-z0-9_-])");
  if (find(spec.key) != nullptr) fail("declared twice");
  for (const ParamSpec& other : specs_) {
    if (starts_with_group(other.key, spec.key) || starts_with_group(spec.key, other.key)) {
      fail(fmt::format("conflicts with '{}': a key cannot be both a value and a group",
                       other.key));
    }
  }
  const Range& r = spec.range;
  if (std::isnan(r.min) || std::isnan(r.max) || r.min > r.max ||
      (r.min == r.max && (r.min_open || r.max_open))) {
    fail(fmt::format("empty range {}", r.to_string()));
  }
  if (spec.default_value) {
    const ParamValue& d = *spec.default_value;
    switch (spec.type) {
      case ParamType::kDouble: {
        const double v = std::get<double>(d);
        if (!std::isfinite(v)) fail("default is not finite");
        if (!r.contains(v)) fail(fmt::format("default {} out of range {}", v, r.to_string()));
        break;
      }
      case ParamType::kInt: {
        const auto v = std::get<std::int64_t>(d);
        if (!r.contains(static_cast<double>(v))) {
          fail(fmt::format("default {} out of range {}", v, r.to_string()));
        }
        break;
      }
      case ParamType::kBool: break;
      case ParamType::kString: {
        const auto& v = std::get<std::string>(d);
        if (!spec.allowed.empty() &&
            std::find(spec.allowed.begin(), spec.allowed.end(), v) == spec.allowed.end()) {
          fail(fmt::format("default {} not one of [{}]", quote_string(v),
                           join(spec.allowed, ", ")));
        }
        break;
      }
      case ParamType::kDoubleList: {
        const auto& v = std::get<std::vector<double>>(d);
        if (spec.size && v.size() != *spec.size) {
          fail(fmt::format("default has {} elements, expected {}", v.size(), *spec.size));
        }
        for (const double e : v) {
          if (!std::isfinite(e) || !r.contains(e)) {
            fail(fmt::format("default element {} not finite or out of range {}", e,
                             r.to_string()));
          }
        }
        break;
      }
    }
  }
  specs_.push_back(std::move(spec));
  return *this;
}

ParamSchema& ParamSchema::add_double(std::string key, std::optional<double> default_value,
                                     Range range, std::string unit, std::string doc) {
  ParamSpec s;
  s.key = std::move(key);
  s.type = ParamType::kDouble;
  if (default_value) s.default_value = ParamValue(std::in_place_type<double>, *default_value);
  s.range = range;
  s.unit = std::move(unit);
  s.doc = std::move(doc);
  return add(std::move(s));
}

ParamSchema& ParamSchema::add_int(std::string key, std::optional<std::int64_t> default_value,
                                  Range range, std::string unit, std::string doc) {
  ParamSpec s;
  s.key = std::move(key);
  s.type = ParamType::kInt;
  if (default_value) {
    s.default_value = ParamValue(std::in_place_type<std::int64_t>, *default_value);
  }
  s.range = range;
  s.unit = std::move(unit);
  s.doc = std::move(doc);
  return add(std::move(s));
}

ParamSchema& ParamSchema::add_bool(std::string key, std::optional<bool> default_value,
                                   std::string doc) {
  ParamSpec s;
  s.key = std::move(key);
  s.type = ParamType::kBool;
  if (default_value) s.default_value = ParamValue(std::in_place_type<bool>, *default_value);
  s.doc = std::move(doc);
  return add(std::move(s));
}

ParamSchema& ParamSchema::add_string(std::string key, std::optional<std::string> default_value,
                                     std::string doc, std::vector<std::string> allowed) {
  ParamSpec s;
  s.key = std::move(key);
  s.type = ParamType::kString;
  if (default_value) {
    s.default_value = ParamValue(std::in_place_type<std::string>, std::move(*default_value));
  }
  s.allowed = std::move(allowed);
  s.doc = std::move(doc);
  return add(std::move(s));
}

ParamSchema& ParamSchema::add_double_list(std::string key,
                                          std::optional<std::vector<double>> default_value,
                                          Range element_range,
                                          std::optional<std::size_t> exact_size, std::string unit,
                                          std::string doc) {
  ParamSpec s;
  s.key = std::move(key);
  s.type = ParamType::kDoubleList;
  if (default_value) {
    s.default_value =
        ParamValue(std::in_place_type<std::vector<double>>, std::move(*default_value));
  }
  s.range = element_range;
  s.size = exact_size;
  s.unit = std::move(unit);
  s.doc = std::move(doc);
  return add(std::move(s));
}

// ---------------------------------------------------------------------------------------------
// ConfigError

namespace {
std::string located(const std::string& file, int line, const std::string& detail) {
  if (line > 0) return fmt::format("{}:{}: {}", file, line, detail);
  return fmt::format("{}: {}", file, detail);
}
}  // namespace

ConfigError::ConfigError(std::string file_, int line_, std::string key_, std::string detail_)
    : std::runtime_error(located(file_, line_, detail_)),
      file(std::move(file_)),
      line(line_),
      key(std::move(key_)),
      detail(std::move(detail_)) {}

// ---------------------------------------------------------------------------------------------
// Params

const Params::Entry& Params::entry(std::string_view key) const {
  const auto it = entries_.find(key);
  if (it == entries_.end()) {
    throw std::out_of_range(
        fmt::format("node '{}': no parameter '{}' is declared", node_name_, key));
  }
  return it->second;
}

namespace {
template <typename T>
const T& typed(const std::string& node, std::string_view key, ParamType declared,
               ParamType wanted, const ParamValue& v) {
  if (declared != wanted) {
    throw std::logic_error(fmt::format("node '{}': parameter '{}' is declared {}, read as {}",
                                       node, key, to_string(declared), to_string(wanted)));
  }
  return std::get<T>(v);
}
}  // namespace

double Params::get_double(std::string_view key) const {
  const Entry& e = entry(key);
  return typed<double>(node_name_, key, e.type, ParamType::kDouble, e.value);
}
std::int64_t Params::get_int(std::string_view key) const {
  const Entry& e = entry(key);
  return typed<std::int64_t>(node_name_, key, e.type, ParamType::kInt, e.value);
}
bool Params::get_bool(std::string_view key) const {
  const Entry& e = entry(key);
  return typed<bool>(node_name_, key, e.type, ParamType::kBool, e.value);
}
const std::string& Params::get_string(std::string_view key) const {
  const Entry& e = entry(key);
  return typed<std::string>(node_name_, key, e.type, ParamType::kString, e.value);
}
const std::vector<double>& Params::get_double_list(std::string_view key) const {
  const Entry& e = entry(key);
  return typed<std::vector<double>>(node_name_, key, e.type, ParamType::kDoubleList, e.value);
}
const ParamValue& Params::value(std::string_view key) const { return entry(key).value; }
ParamType Params::type(std::string_view key) const { return entry(key).type; }
const std::string& Params::source(std::string_view key) const { return entry(key).source; }
std::string Params::source_file(std::string_view key) const {
  const std::string& src = source(key);
  const auto colon = src.rfind(':');
  return colon == std::string::npos ? src : src.substr(0, colon);
}
std::vector<std::string> Params::keys() const { return order_; }

// ---------------------------------------------------------------------------------------------
// Loading

// Internal: walks one YAML document against a schema and assembles Params. Not for other use.
class ParamsBuilder {
 public:
  ParamsBuilder(const ParamSchema& schema, std::string file)
      : schema_(schema), file_(std::move(file)) {}

  Params from_document(const YAML::Node& root) {
    if (root.IsNull() || !root.IsDefined()) {
      group_lines_[""] = 1;
    } else if (!root.IsMap()) {
      fail(line_of(root, 1), "",
           fmt::format("expected a map of parameters, got {}", describe_node(root)));
    } else {
      walk(root, "", line_of(root, 1));
    }
    return finish();
  }

  // `base` with each "key=value" of `assignments` put in (value as a YAML scalar or flow list).
  Params with_assignments(Params base, const std::vector<std::string>& assignments) {
    for (const std::string& a : assignments) {
      const auto eq = a.find('=');
      if (eq == std::string::npos || eq == 0) fail(0, "", fmt::format("'{}': expected key=value", a));
      const std::string key = a.substr(0, eq);
      const ParamSpec* spec = schema_.find(key);
      if (!spec) fail(0, key, fmt::format("{}: unknown parameter of node '{}'", key, schema_.node_name()));
      YAML::Node v;
      try {
        v = YAML::Load(a.substr(eq + 1));
      } catch (const YAML::Exception& e) {
        fail(0, key, fmt::format("{}: YAML syntax error: {}", key, e.msg));
      }
      Params::Entry& e = base.entries_.at(key);
      e.value = parse(*spec, v, 0);
      e.source = file_;
    }
    return base;
  }

  Params defaults_only() {
    for (const ParamSpec& spec : schema_.specs()) {
      if (!spec.default_value) {
        fail(0, spec.key, fmt::format("missing required key '{}' (declared without default)",
                                      spec.key));
      }
    }
    return finish();
  }

 private:
  [[noreturn]] void fail(int line, std::string key, std::string detail) const {
    throw ConfigError(file_, line, std::move(key), std::move(detail));
  }

  static int line_of(const YAML::Node& n, int fallback) {
    const YAML::Mark m = n.Mark();
    return m.is_null() || m.line < 0 ? fallback : m.line + 1;
  }

  void walk(const YAML::Node& map, const std::string& prefix, int map_line) {
    group_lines_.emplace(prefix, map_line);
    for (auto it = map.begin(); it != map.end(); ++it) {
      const YAML::Node k = it->first;  // copies: the iterator yields temporaries
      const YAML::Node v = it->second;
      const int key_line = line_of(k, map_line);
      if (!k.IsScalar()) {
        fail(key_line, prefix, fmt::format("expected a scalar key, got {}", describe_node(k)));
      }
      const std::string full = prefix.empty() ? k.Scalar() : prefix + "." + k.Scalar();
      if (const ParamSpec* spec = schema_.find(full)) {
        if (const auto seen = seen_.find(full); seen != seen_.end()) {
          fail(key_line, full,
               fmt::format("{}: given twice (first at line {})", full, seen->second));
        }
        seen_.emplace(full, key_line);
        values_.emplace(full, Value{parse(*spec, v, key_line),
                                    fmt::format("{}:{}", file_, key_line)});
      } else if (schema_.is_group(full)) {
        if (v.IsNull()) {
          group_lines_.emplace(full, key_line);
        } else if (!v.IsMap()) {
          fail(line_of(v, key_line), full,
               fmt::format("{}: expected a map (parameter group), got {}", full,
                           describe_node(v)));
        } else {
          walk(v, full, line_of(v, key_line));
        }
      } else if (prefix.empty() && full == schema_.node_name() && v.IsMap()) {
        fail(key_line, full,
             fmt::format("unknown key '{}' (the file is the parameter map of node '{}' itself: "
                         "remove this level)",
                         full, full));
      } else {
        fail(key_line, full, unknown_key_message(full));
      }
    }
  }

  std::string unknown_key_message(const std::string& key) const {
    // Closest declared key or group within edit distance 2; else a key with the same last
    // segment (the value was probably written at the wrong nesting level).
    std::string best;
    std::size_t best_distance = 3;
    std::set<std::string> candidates;
    for (const ParamSpec& s : schema_.specs()) {
      for (std::size_t dot = s.key.find('.'); dot != std::string::npos;
           dot = s.key.find('.', dot + 1)) {
        candidates.insert(s.key.substr(0, dot));
      }
    }
    const auto consider = [&](const std::string& c) {
      const std::size_t d = edit_distance(key, c);
      if (d < best_distance) {
        best_distance = d;
        best = c;
      }
    };
    for (const ParamSpec& s : schema_.specs()) consider(s.key);
    for (const std::string& g : candidates) consider(g);
    if (best.empty()) {
      for (const ParamSpec& s : schema_.specs()) {
        if (last_segment(s.key) == last_segment(key)) {
          best = s.key;
          break;
        }
      }
    }
    if (best.empty()) return fmt::format("unknown key '{}'", key);
    return fmt::format("unknown key '{}' (did you mean '{}'?)", key, best);
  }

  // Parses a double-typed scalar; element lists pass `key` as "gains[2]".
  double parse_double_scalar(const ParamSpec& spec, const std::string& key, const YAML::Node& v,
                             int line) const {
    if (!v.IsScalar()) {
      fail(line, key, fmt::format("{}: expected double, got {}", key, describe_node(v)));
    }
    const ScalarKind kind = classify(v);
    if (kind != ScalarKind::kDouble && kind != ScalarKind::kInt) {
      fail(line, key, fmt::format("{}: expected double, got {}", key, describe_node(v)));
    }
    const double d = parse_double(v.Scalar());
    if (!std::isfinite(d)) {
      fail(line, key, fmt::format("{}: expected finite double, got {}", key, v.Scalar()));
    }
    if (!spec.range.contains(d)) {
      fail(line, key,
           fmt::format("{}: {} out of range {}", key, v.Scalar(), spec.range.to_string()));
    }
    return d;
  }

  ParamValue parse(const ParamSpec& spec, const YAML::Node& v, int key_line) const {
    const std::string& key = spec.key;
    // A null value sits on the key's line; yaml-cpp marks it at the next token.
    const int line = v.IsNull() ? key_line : line_of(v, key_line);
    switch (spec.type) {
      case ParamType::kDouble: return parse_double_scalar(spec, key, v, line);
      case ParamType::kInt: {
        if (!v.IsScalar() || classify(v) != ScalarKind::kInt) {
          fail(line, key, fmt::format("{}: expected int, got {}", key, describe_node(v)));
        }
        std::int64_t i = 0;
        if (!parse_int(v.Scalar(), i)) {
          fail(line, key, fmt::format("{}: {} does not fit in a 64-bit int", key, v.Scalar()));
        }
        if (!spec.range.contains(static_cast<double>(i))) {
          fail(line, key,
               fmt::format("{}: {} out of range {}", key, v.Scalar(), spec.range.to_string()));
        }
        return ParamValue(std::in_place_type<std::int64_t>, i);
      }
      case ParamType::kBool: {
        if (!v.IsScalar() || classify(v) != ScalarKind::kBool) {
          fail(line, key, fmt::format("{}: expected bool, got {}", key, describe_node(v)));
        }
        const char c = v.Scalar()[0];
        return ParamValue(std::in_place_type<bool>, c == 't' || c == 'T');
      }
      case ParamType::kString: {
        if (!v.IsScalar()) {
          fail(line, key, fmt::format("{}: expected string, got {}", key, describe_node(v)));
        }
        const std::string& s = v.Scalar();
        if (!spec.allowed.empty() &&
            std::find(spec.allowed.begin(), spec.allowed.end(), s) == spec.allowed.end()) {
          fail(line, key,
               fmt::format("{}: {} not one of [{}]", key, quote_string(s),
                           join(spec.allowed, ", ")));
        }
        return ParamValue(std::in_place_type<std::string>, s);
      }
      case ParamType::kDoubleList: {
        if (!v.IsSequence()) {
          fail(line, key,
               fmt::format("{}: expected list of double, got {}", key, describe_node(v)));
        }
        if (spec.size && v.size() != *spec.size) {
          fail(line, key,
               fmt::format("{}: expected {} elements, got {}", key, *spec.size, v.size()));
        }
        std::vector<double> out;
        out.reserve(v.size());
        for (std::size_t i = 0; i < v.size(); ++i) {
          const YAML::Node e = v[i];
          const std::string element_key = fmt::format("{}[{}]", key, i);
          const int element_line = e.IsNull() ? line : line_of(e, line);
          out.push_back(parse_double_scalar(spec, element_key, e, element_line));
        }
        return ParamValue(std::in_place_type<std::vector<double>>, std::move(out));
      }
    }
    fail(line, key, "unsupported type");
  }

  // Line of the innermost map present in the file that would hold `key`, or 1.
  int enclosing_line(const std::string& key) const {
    std::string prefix = key;
    while (true) {
      const std::size_t dot = prefix.rfind('.');
      prefix = dot == std::string::npos ? std::string() : prefix.substr(0, dot);
      if (const auto it = group_lines_.find(prefix); it != group_lines_.end()) return it->second;
      if (prefix.empty()) return 1;
    }
  }

  Params finish() {
    Params p;
    p.node_name_ = schema_.node_name();
    for (const ParamSpec& spec : schema_.specs()) {
      Params::Entry e{spec.type, ParamValue{}, "default"};
      if (auto it = values_.find(spec.key); it != values_.end()) {
        e.value = std::move(it->second.value);
        e.source = std::move(it->second.source);
      } else if (spec.default_value) {
        e.value = *spec.default_value;
      } else {
        fail(enclosing_line(spec.key), spec.key,
             fmt::format("missing required key '{}'", spec.key));
      }
      p.order_.push_back(spec.key);
      p.entries_.emplace(spec.key, std::move(e));
    }
    return p;
  }

  struct Value {
    ParamValue value;
    std::string source;
  };

  const ParamSchema& schema_;
  std::string file_;
  std::map<std::string, int> group_lines_;  // group prefix ("" = root) -> line of its map
  std::map<std::string, int> seen_;         // key -> line where it was given
  std::map<std::string, Value> values_;
};

Params load_params_from_string(const ParamSchema& schema, std::string_view yaml_text,
                               std::string_view source_name) {
  const std::string file(source_name);
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    const int line = e.mark.is_null() || e.mark.line < 0 ? 1 : e.mark.line + 1;
    throw ConfigError(file, line, "", "YAML syntax error: " + e.msg);
  }
  if (docs.size() > 1) {
    const int line = docs[1].Mark().is_null() ? 1 : docs[1].Mark().line + 1;
    throw ConfigError(file, line, "",
                      fmt::format("expected one YAML document, got {}", docs.size()));
  }
  ParamsBuilder builder(schema, file);
  return builder.from_document(docs.empty() ? YAML::Node() : docs.front());
}

Params load_params(const ParamSchema& schema, const std::filesystem::path& yaml_file) {
  const std::string file = yaml_file.string();
  std::error_code ec;
  if (std::filesystem::is_directory(yaml_file, ec)) throw ConfigError(file, 0, "", "cannot open");
  std::ifstream in(yaml_file, std::ios::binary);
  if (!in) throw ConfigError(file, 0, "", "cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError(file, 0, "", "cannot open");
  return load_params_from_string(schema, text.str(), file);
}

Params defaults(const ParamSchema& schema) {
  ParamsBuilder builder(schema, "defaults");
  return builder.defaults_only();
}

Params with_overrides(const ParamSchema& schema, Params base, const std::vector<std::string>& assignments) {
  ParamsBuilder builder(schema, "--param");
  return builder.with_assignments(std::move(base), assignments);
}

// ---------------------------------------------------------------------------------------------
// describe / to_yaml

std::string describe(const ParamSchema& schema) {
  using Row = std::array<std::string, 6>;
  std::vector<Row> rows;
  rows.push_back({"key", "type", "default", "range", "unit", "description"});
  for (const ParamSpec& s : schema.specs()) {
    std::string range = "-";
    if (s.type == ParamType::kString && !s.allowed.empty()) {
      range = "{" + join(s.allowed, ", ") + "}";
    } else if ((s.type == ParamType::kDouble || s.type == ParamType::kInt ||
                s.type == ParamType::kDoubleList) &&
               !s.range.is_unbounded()) {
      range = s.range.to_string();
    }
    rows.push_back({s.key, type_name(s),
                    s.default_value ? format_value(*s.default_value) : "(required)", range,
                    s.unit.empty() ? "-" : s.unit, s.doc});
  }
  std::array<std::size_t, 6> width{};
  for (const Row& r : rows) {
    for (std::size_t c = 0; c < r.size(); ++c) width[c] = std::max(width[c], r[c].size());
  }
  std::string out = fmt::format("Parameters of node '{}':\n", schema.node_name());
  for (const Row& r : rows) {
    std::string line = " ";
    for (std::size_t c = 0; c + 1 < r.size(); ++c) {
      line += fmt::format(" {:<{}} ", r[c], width[c]);
    }
    line += " " + r.back();
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out += line + "\n";
  }
  return out;
}

namespace {
void emit_group(YAML::Emitter& out, const Params& params, const std::vector<std::string>& keys,
                const std::string& prefix) {
  // Children of `prefix` in first-appearance order: a leaf or a subgroup per segment.
  std::vector<std::string> children;
  for (const std::string& k : keys) {
    const std::string rest = prefix.empty() ? k : k.substr(prefix.size() + 1);
    const std::string child = rest.substr(0, rest.find('.'));
    if (std::find(children.begin(), children.end(), child) == children.end()) {
      children.push_back(child);
    }
  }
  out << YAML::BeginMap;
  for (const std::string& child : children) {
    const std::string full = prefix.empty() ? child : prefix + "." + child;
    out << YAML::Key << child << YAML::Value;
    if (std::find(keys.begin(), keys.end(), full) != keys.end()) {
      const ParamValue& v = params.value(full);
      if (const auto* s = std::get_if<std::string>(&v)) {
        out << YAML::DoubleQuoted << *s;
      } else if (const auto* l = std::get_if<std::vector<double>>(&v)) {
        out << YAML::Flow << YAML::BeginSeq;
        for (const double e : *l) out << format_double(e);
        out << YAML::EndSeq;
      } else {
        out << format_value(v);
      }
    } else {
      std::vector<std::string> sub;
      for (const std::string& k : keys) {
        if (starts_with_group(k, full)) sub.push_back(k);
      }
      emit_group(out, params, sub, full);
    }
  }
  out << YAML::EndMap;
}
}  // namespace

std::string to_yaml(const Params& params) {
  const std::vector<std::string> keys = params.keys();
  if (keys.empty()) return "{}\n";
  YAML::Emitter out;
  emit_group(out, params, keys, "");
  return std::string(out.c_str()) + "\n";
}

}  // namespace felis::node
