// Structured logging for nodes: one spdlog logger per node, to stderr, as text or JSON lines.
//
//   text: [2026-12-13 15:40:00.123] [info] [imu] opened /dev/ttyUSB0 at 921600 baud
//   json: {"t":1797176400.123456789,"level":"info","node":"imu","msg":"opened ..."}
//
// JSON: "t" is Unix time in seconds with nanosecond digits (a JSON number), "level" is the
// spdlog level name (trace, debug, info, warning, error, critical), "msg" is escaped per
// RFC 8259 (quotes, backslashes, control characters; invalid UTF-8 bytes become U+FFFD), so
// every line parses whatever a message contains (device bytes, paths, quotes).
//
// Loggers are not registered in spdlog's global registry: each node owns its own, with its own
// level. Per-node levels come from one spec string, as on a command line or in
// FELIS_LOG_LEVEL: "info,imu=debug,planner=trace" (a bare level is the default for all).
// Logging allocates and may block on stderr: never log in a control tick (STYLE.md rule 5).
#pragma once

#include <spdlog/common.h>
#include <spdlog/logger.h>

#include <map>
#include <memory>
#include <string>
#include <string_view>

namespace felis::node {

using Level = spdlog::level::level_enum;

enum class LogFormat { kText, kJson };

// "trace", "debug", "info", "warn" / "warning", "error", "critical", "off" (case-insensitive).
// Throws std::invalid_argument: "unknown log level 'x' (expected one of trace, debug, info,
// warn, error, critical, off)".
Level parse_level(std::string_view name);
// "text" or "json"; throws std::invalid_argument otherwise.
LogFormat parse_log_format(std::string_view name);

// A default level plus overrides by node name, parsed from "info,imu=debug,planner=trace".
class LevelSpec {
 public:
  LevelSpec() = default;
  explicit LevelSpec(Level default_level) : default_(default_level) {}
  // Throws std::invalid_argument naming the bad entry.
  static LevelSpec parse(std::string_view spec);

  Level level_for(std::string_view node_name) const;
  Level default_level() const { return default_; }

 private:
  Level default_ = Level::info;
  std::map<std::string, Level, std::less<>> per_node_;
};

// A logger named after the node, writing to stderr.
std::shared_ptr<spdlog::logger> make_logger(std::string node_name, Level level,
                                            LogFormat format);
// Same, writing to `sink` (tests, files, a log topic).
std::shared_ptr<spdlog::logger> make_logger(std::string node_name, Level level,
                                            LogFormat format, spdlog::sink_ptr sink);

// The formatter behind LogFormat::kJson, for other sinks.
std::unique_ptr<spdlog::formatter> make_json_formatter();
// Text pattern of LogFormat::kText.
inline constexpr std::string_view kTextPattern = "[%Y-%m-%d %H:%M:%S.%e] [%l] [%n] %v";

// Appends `text` to `out` as the contents of a JSON string (no surrounding quotes).
void append_json_escaped(std::string_view text, std::string& out);
std::string json_escape(std::string_view text);

}  // namespace felis::node
