#include "felis/node/logging.h"

#include <fmt/format.h>
#include <spdlog/formatter.h>
#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/stdout_sinks.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <stdexcept>
#include <utility>

namespace felis::node {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// Length of the valid UTF-8 sequence at s[i], or 0 if the bytes there are not one.
std::size_t utf8_sequence_length(std::string_view s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const auto cont = [&](std::size_t k, unsigned char lo = 0x80, unsigned char hi = 0xBF) {
    return k < s.size() && byte(k) >= lo && byte(k) <= hi;
  };
  const unsigned char b = byte(i);
  if (b < 0x80) return 1;
  if (b >= 0xC2 && b <= 0xDF) return cont(i + 1) ? 2 : 0;
  if (b == 0xE0) return cont(i + 1, 0xA0, 0xBF) && cont(i + 2) ? 3 : 0;
  if ((b >= 0xE1 && b <= 0xEC) || b == 0xEE || b == 0xEF) {
    return cont(i + 1) && cont(i + 2) ? 3 : 0;
  }
  if (b == 0xED) return cont(i + 1, 0x80, 0x9F) && cont(i + 2) ? 3 : 0;  // no surrogates
  if (b == 0xF0) return cont(i + 1, 0x90, 0xBF) && cont(i + 2) && cont(i + 3) ? 4 : 0;
  if (b >= 0xF1 && b <= 0xF3) return cont(i + 1) && cont(i + 2) && cont(i + 3) ? 4 : 0;
  if (b == 0xF4) return cont(i + 1, 0x80, 0x8F) && cont(i + 2) && cont(i + 3) ? 4 : 0;
  return 0;
}

template <typename Out>
void escape_into(std::string_view text, Out& out) {
  constexpr std::string_view kReplacement = "\xEF\xBF\xBD";  // U+FFFD
  static constexpr char kHex[] = "0123456789abcdef";
  std::size_t i = 0;
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x80) {
      const std::size_t n = utf8_sequence_length(text, i);
      if (n == 0) {
        out.append(kReplacement.data(), kReplacement.data() + kReplacement.size());
        ++i;
      } else {
        out.append(text.data() + i, text.data() + i + n);
        i += n;
      }
      continue;
    }
    switch (c) {
      case '"': out.append(std::string_view("\\\"")); break;
      case '\\': out.append(std::string_view("\\\\")); break;
      case '\n': out.append(std::string_view("\\n")); break;
      case '\r': out.append(std::string_view("\\r")); break;
      case '\t': out.append(std::string_view("\\t")); break;
      case '\b': out.append(std::string_view("\\b")); break;
      case '\f': out.append(std::string_view("\\f")); break;
      default:
        if (c < 0x20) {
          const std::array<char, 6> u{'\\', 'u', '0', '0', kHex[c >> 4], kHex[c & 0xF]};
          out.append(u.data(), u.data() + u.size());
        } else {
          out.push_back(static_cast<char>(c));
        }
    }
    ++i;
  }
}

// Adapts std::string to the append(first, last) / append(string_view) / push_back interface
// that fmt::memory_buffer has.
struct StringOut {
  std::string& s;
  void append(const char* first, const char* last) { s.append(first, last); }
  void append(std::string_view v) { s.append(v); }
  void push_back(char c) { s.push_back(c); }
};

struct BufferOut {
  spdlog::memory_buf_t& b;
  void append(const char* first, const char* last) { b.append(first, last); }
  void append(std::string_view v) { b.append(v.data(), v.data() + v.size()); }
  void push_back(char c) { b.push_back(c); }
};

class JsonFormatter final : public spdlog::formatter {
 public:
  void format(const spdlog::details::log_msg& msg, spdlog::memory_buf_t& dest) override {
    BufferOut out{dest};
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                        msg.time.time_since_epoch())
                        .count();
    const long long seconds = ns >= 0 ? ns / 1'000'000'000 : -((-ns + 999'999'999) / 1'000'000'000);
    const long long fraction = ns - seconds * 1'000'000'000;
    fmt::format_to(std::back_inserter(dest), "{{\"t\":{}.{:09d},\"level\":\"", seconds,
                   fraction);
    const auto level = spdlog::level::to_string_view(msg.level);
    escape_into(std::string_view(level.data(), level.size()), out);
    out.append(std::string_view("\",\"node\":\""));
    escape_into(std::string_view(msg.logger_name.data(), msg.logger_name.size()), out);
    out.append(std::string_view("\",\"msg\":\""));
    escape_into(std::string_view(msg.payload.data(), msg.payload.size()), out);
    out.append(std::string_view("\"}\n"));
  }
  std::unique_ptr<spdlog::formatter> clone() const override {
    return std::make_unique<JsonFormatter>();
  }
};

constexpr std::string_view kLevelList = "trace, debug, info, warn, error, critical, off";

}  // namespace

void append_json_escaped(std::string_view text, std::string& out) {
  StringOut o{out};
  escape_into(text, o);
}

std::string json_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  append_json_escaped(text, out);
  return out;
}

Level parse_level(std::string_view name) {
  const std::string n = lower(trim(name));
  if (n == "trace") return Level::trace;
  if (n == "debug") return Level::debug;
  if (n == "info") return Level::info;
  if (n == "warn" || n == "warning") return Level::warn;
  if (n == "error" || n == "err") return Level::err;
  if (n == "critical" || n == "fatal") return Level::critical;
  if (n == "off") return Level::off;
  throw std::invalid_argument(
      fmt::format("unknown log level '{}' (expected one of {})", name, kLevelList));
}

LogFormat parse_log_format(std::string_view name) {
  const std::string n = lower(trim(name));
  if (n == "text") return LogFormat::kText;
  if (n == "json") return LogFormat::kJson;
  throw std::invalid_argument(
      fmt::format("unknown log format '{}' (expected text or json)", name));
}

LevelSpec LevelSpec::parse(std::string_view spec) {
  LevelSpec out;
  std::size_t start = 0;
  while (start <= spec.size()) {
    const std::size_t comma = spec.find(',', start);
    const std::string_view item =
        trim(spec.substr(start, comma == std::string_view::npos ? spec.npos : comma - start));
    if (!item.empty()) {
      const std::size_t eq = item.find('=');
      if (eq == std::string_view::npos) {
        out.default_ = parse_level(item);
      } else {
        const std::string_view node = trim(item.substr(0, eq));
        if (node.empty()) {
          throw std::invalid_argument(
              fmt::format("log level spec '{}': entry '{}' has no node name", spec, item));
        }
        out.per_node_[std::string(node)] = parse_level(item.substr(eq + 1));
      }
    }
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

Level LevelSpec::level_for(std::string_view node_name) const {
  const auto it = per_node_.find(node_name);
  return it == per_node_.end() ? default_ : it->second;
}

std::unique_ptr<spdlog::formatter> make_json_formatter() {
  return std::make_unique<JsonFormatter>();
}

std::shared_ptr<spdlog::logger> make_logger(std::string node_name, Level level,
                                            LogFormat format, spdlog::sink_ptr sink) {
  if (!sink) throw std::invalid_argument("make_logger: null sink");
  if (format == LogFormat::kJson) {
    sink->set_formatter(make_json_formatter());
  } else {
    sink->set_formatter(std::make_unique<spdlog::pattern_formatter>(std::string(kTextPattern)));
  }
  auto logger = std::make_shared<spdlog::logger>(std::move(node_name), std::move(sink));
  logger->set_level(level);
  logger->flush_on(Level::warn);
  return logger;
}

std::shared_ptr<spdlog::logger> make_logger(std::string node_name, Level level,
                                            LogFormat format) {
  return make_logger(std::move(node_name), level, format,
                     std::make_shared<spdlog::sinks::stderr_sink_mt>());
}

}  // namespace felis::node
