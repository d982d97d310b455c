// Node parameters: typed declarations (type, default, range, unit, doc) in one schema, values
// loaded from a YAML file and validated at the boundary with precise, located errors.
//
//   ParamSchema schema("imu");
//   schema.add_double("rate_hz", 400.0, Range::closed(1, 1000), "Hz", "sample rate")
//         .add_string("port", std::nullopt, "serial device")            // required
//         .add_int("transport.udp.port", 7400, Range::closed(1, 65535), "", "UDP port");
//   Params p = load_params(schema, "imu.yaml");   // throws ConfigError
//   double rate = p.get_double("rate_hz");
//
// File format: the file is the node's parameter map. A dotted key "transport.udp.port" may be
// written nested (transport: {udp: {port: 7400}}) or flat ("transport.udp.port": 7400), or mixed.
// Scalars follow the YAML 1.2 core schema: plain 12 is an int, plain 1.5 / 1e3 / .inf / .nan a
// double, true/false (any case style) a bool; quoted scalars are always strings.
//   double      accepts int or double scalars; NaN and +-inf are rejected
//   int         accepts int scalars (decimal or 0x hex) that fit int64; doubles are rejected
//   bool        accepts true/false only (not yes/no/on/off)
//   string      accepts any non-null scalar as written; optionally one of a list of values
//   double list accepts a sequence of doubles, each checked against the range; optional size
//
// Errors read "<file>:<line>: <key>: <problem>" (line 1-based), e.g.
//   cfg.yaml:5: rate_hz: 5000 out of range [1, 1000]
// Validation stops at the first problem, in document order, then missing keys in declaration
// order. Misuse of the API (bad declarations, getters with the wrong key or type) throws
// std::invalid_argument / std::out_of_range / std::logic_error instead.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace felis::node {

// A closed, half-open or open interval of the real line; infinite ends are unbounded. Used for
// doubles, ints and each element of double lists.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;  // true: min itself is excluded, "(min, ..."
  bool max_open = false;  // true: max itself is excluded, "..., max)"

  static Range any() { return {}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range at_least(double lo) { return closed(lo, std::numeric_limits<double>::infinity()); }
  static Range at_most(double hi) { return closed(-std::numeric_limits<double>::infinity(), hi); }
  static Range greater_than(double lo) {
    return {lo, std::numeric_limits<double>::infinity(), true, false};
  }
  static Range positive() { return greater_than(0.0); }

  bool contains(double v) const;
  bool is_unbounded() const;
  // "[1, 1000]", "(0, inf)", "(-inf, 5]".
  std::string to_string() const;
};

enum class ParamType { kDouble, kInt, kBool, kString, kDoubleList };
std::string_view to_string(ParamType type);

using ParamValue = std::variant<double, std::int64_t, bool, std::string, std::vector<double>>;

// One declared parameter. `default_value` empty: the key is required in every file.
struct ParamSpec {
  std::string key;  // dotted path, segments [A-Za-z0-9_-]+
  ParamType type = ParamType::kDouble;
  std::optional<ParamValue> default_value;
  Range range;                       // kDouble, kInt, and each element of kDoubleList
  std::optional<std::size_t> size;   // kDoubleList: exact element count, if fixed
  std::vector<std::string> allowed;  // kString: allowed values; empty means any
  std::string unit;                  // SI unit ("Hz", "rad", "m/s"), empty if dimensionless
  std::string doc;
};

// The declarations of one node, in declaration order. Each add_* checks the declaration itself
// (key syntax, duplicates, a key that is both a value and a group, default in range, non-empty
// range) and throws std::invalid_argument naming the key.
class ParamSchema {
 public:
  explicit ParamSchema(std::string node_name);

  ParamSchema& add_double(std::string key, std::optional<double> default_value, Range range,
                          std::string unit, std::string doc);
  ParamSchema& add_int(std::string key, std::optional<std::int64_t> default_value, Range range,
                       std::string unit, std::string doc);
  ParamSchema& add_bool(std::string key, std::optional<bool> default_value, std::string doc);
  ParamSchema& add_string(std::string key, std::optional<std::string> default_value,
                          std::string doc, std::vector<std::string> allowed = {});
  ParamSchema& add_double_list(std::string key, std::optional<std::vector<double>> default_value,
                               Range element_range, std::optional<std::size_t> exact_size,
                               std::string unit, std::string doc);

  const std::string& node_name() const { return node_name_; }
  const std::vector<ParamSpec>& specs() const { return specs_; }
  const ParamSpec* find(std::string_view key) const;  // nullptr if not declared
  // True if `prefix` is a group: some declared key starts with "<prefix>.".
  bool is_group(std::string_view prefix) const;

 private:
  ParamSchema& add(ParamSpec spec);

  std::string node_name_;
  std::vector<ParamSpec> specs_;
};

// Located validation error. what() is the full message "<file>:<line>: <detail>", or
// "<file>: <detail>" when no line applies (line == 0, e.g. the file cannot be opened).
struct ConfigError : std::runtime_error {
  ConfigError(std::string file, int line, std::string key, std::string detail);

  std::string file;    // as given to the loader ("defaults" for defaults())
  int line = 0;        // 1-based; 0 when not applicable
  std::string key;     // the parameter concerned ("gains[2]" for list elements), may be empty
  std::string detail;  // the message after the location, e.g. "gain: expected double, got ..."
};

// Validated, immutable parameter values of one node, each with where it came from.
class Params {
 public:
  const std::string& node_name() const { return node_name_; }

  // Each getter throws std::out_of_range for an undeclared key and std::logic_error when the
  // key is declared with another type: both are programming errors, not config errors.
  double get_double(std::string_view key) const;
  std::int64_t get_int(std::string_view key) const;
  bool get_bool(std::string_view key) const;
  const std::string& get_string(std::string_view key) const;
  const std::vector<double>& get_double_list(std::string_view key) const;

  const ParamValue& value(std::string_view key) const;
  ParamType type(std::string_view key) const;
  // "file.yaml:12" for a value read from a file, "default" for a declared default.
  const std::string& source(std::string_view key) const;
  // The file part of source(): "file.yaml" (or "default"), for errors that name the file.
  std::string source_file(std::string_view key) const;
  // Keys in declaration order.
  std::vector<std::string> keys() const;

 private:
  friend class ParamsBuilder;  // internal to params.cpp: the loader fills a Params
  struct Entry {
    ParamType type;
    ParamValue value;
    std::string source;
  };
  const Entry& entry(std::string_view key) const;

  std::string node_name_;
  std::vector<std::string> order_;
  std::map<std::string, Entry, std::less<>> entries_;
};

// Reads and validates a parameter file. Keys absent from the file take their defaults.
// Throws ConfigError ("<file>: cannot open", syntax, type, range, unknown or missing keys).
Params load_params(const ParamSchema& schema, const std::filesystem::path& yaml_file);
// Same for YAML text; `source_name` stands in for the file name in errors and sources.
Params load_params_from_string(const ParamSchema& schema, std::string_view yaml_text,
                               std::string_view source_name);
// All defaults. Throws ConfigError "defaults: missing required key '<key>'" for the first
// required key (declaration order).
Params defaults(const ParamSchema& schema);

// `base` with "key=value" assignments (e.g. from --param) put in, each value validated as in a file
// (YAML scalar or flow list). Throws ConfigError("--param", 0, key, ...) for an unknown key or a
// bad value; source() of an assigned key is "--param".
Params with_overrides(const ParamSchema& schema, Params base, const std::vector<std::string>& assignments);

// Human-readable table for --help: key, type, default, range, unit, doc; one row per key.
std::string describe(const ParamSchema& schema);
// The effective values as a nested YAML map (a valid parameter file for the same schema), for
// logging and recording what a node actually ran with.
std::string to_yaml(const Params& params);
// A value as it would be written in YAML ("400", "true", "[1, 2]", "\"a b\"").
std::string format_value(const ParamValue& value);

}  // namespace felis::node
