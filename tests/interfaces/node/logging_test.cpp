// Logging: text and JSON line formats, JSON escaping (checked by decoding it back), levels.
#include "felis/node/logging.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>

#include <chrono>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>

namespace felis::node {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

struct Captured {
  std::ostringstream out;
  std::shared_ptr<spdlog::logger> logger;
  Captured(const std::string& node, Level level, LogFormat format)
      : logger(make_logger(node, level, format,
                           std::make_shared<spdlog::sinks::ostream_sink_mt>(out))) {}
  std::string text() {
    logger->flush();
    return out.str();
  }
};

// Decodes the body of a JSON string (RFC 8259 escapes), independent of the encoder under test.
// nullopt if it is not valid JSON string content (raw control characters, bad escapes).
std::optional<std::string> json_decode(std::string_view s) {
  std::string out;
  const auto put_utf8 = [&](unsigned cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  };
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == '"') return std::nullopt;
    if (c != '\\') {
      out += static_cast<char>(c);
      continue;
    }
    if (++i >= s.size()) return std::nullopt;
    switch (s[i]) {
      case '"': out += '"'; break;
      case '\\': out += '\\'; break;
      case '/': out += '/'; break;
      case 'n': out += '\n'; break;
      case 'r': out += '\r'; break;
      case 't': out += '\t'; break;
      case 'b': out += '\b'; break;
      case 'f': out += '\f'; break;
      case 'u': {
        if (i + 4 >= s.size()) return std::nullopt;
        const std::string hex(s.substr(i + 1, 4));
        if (hex.size() != 4 || hex.find_first_not_of("0123456789abcdefABCDEF") != hex.npos) {
          return std::nullopt;
        }
        put_utf8(static_cast<unsigned>(std::stoul(hex, nullptr, 16)));
        i += 4;
        break;
      }
      default: return std::nullopt;
    }
  }
  return out;
}

TEST(JsonEscape, EscapesQuotesBackslashesAndControlCharacters) {
  EXPECT_EQ(json_escape("plain"), "plain");
  EXPECT_EQ(json_escape("say \"hi\""), "say \\\"hi\\\"");
  EXPECT_EQ(json_escape("C:\\dev\\tty"), "C:\\\\dev\\\\tty");
  EXPECT_EQ(json_escape("a\nb\tc\rd\be\ff"), "a\\nb\\tc\\rd\\be\\ff");
  EXPECT_EQ(json_escape(std::string("\x01\x1f\x00", 3)), "\\u0001\\u001f\\u0000");
  EXPECT_EQ(json_escape("\x7f"), "\x7f");  // DEL needs no escape
}

TEST(JsonEscape, KeepsValidUtf8AndReplacesInvalidBytes) {
  EXPECT_EQ(json_escape("\xC3\xBC"), "\xC3\xBC");                  // ü
  EXPECT_EQ(json_escape("\xE2\x82\xAC"), "\xE2\x82\xAC");          // €
  EXPECT_EQ(json_escape("\xF0\x9F\x90\x88"), "\xF0\x9F\x90\x88");  // cat
  const std::string fffd = "\xEF\xBF\xBD";
  EXPECT_EQ(json_escape("\xff"), fffd);
  EXPECT_EQ(json_escape("a\x80z"), "a" + fffd + "z");       // lone continuation byte
  EXPECT_EQ(json_escape("\xC0\xAF"), fffd + fffd);          // overlong '/'
  EXPECT_EQ(json_escape("\xED\xA0\x80"), fffd + fffd + fffd);  // UTF-16 surrogate
  EXPECT_EQ(json_escape("\xE2\x82"), fffd + fffd);          // truncated at the end
  EXPECT_EQ(json_escape("\xF4\x90\x80\x80"), fffd + fffd + fffd + fffd);  // > U+10FFFF
}

TEST(JsonEscape, DecodesBackToTheOriginal) {
  const std::string original = "quote \" backslash \\ newline \n tab \t bell \a nul " +
                               std::string(1, '\0') + " unicode \xC3\xBC\xE2\x82\xAC end";
  const auto decoded = json_decode(json_escape(original));
  ASSERT_TRUE(decoded.has_value());
  EXPECT_EQ(*decoded, original);
}

TEST(Logging, JsonLineHasTimeLevelNodeAndEscapedMessage) {
  Captured c("imu", Level::info, LogFormat::kJson);
  c.logger->info("port \"{}\" said:\n{}", "/dev/ttyUSB0", "\x01\xff");
  const std::string line = c.text();
  const std::regex shape(
      R"re(^\{"t":[0-9]+\.[0-9]{9},"level":"info","node":"imu","msg":"(.*)"\}\n$)re");
  std::smatch m;
  ASSERT_TRUE(std::regex_match(line, m, shape)) << line;
  const auto msg = json_decode(m[1].str());
  ASSERT_TRUE(msg.has_value()) << m[1].str();
  EXPECT_EQ(*msg, "port \"/dev/ttyUSB0\" said:\n\x01\xEF\xBF\xBD");
}

TEST(Logging, JsonTimeIsUnixSeconds) {
  Captured c("n", Level::info, LogFormat::kJson);
  c.logger->info("x");
  const std::string line = c.text();
  const double t = std::stod(line.substr(5));
  const double now = std::chrono::duration<double>(
                         std::chrono::system_clock::now().time_since_epoch())
                         .count();
  EXPECT_NEAR(t, now, 60.0);
}

TEST(Logging, JsonLevelNames) {
  Captured c("n", Level::trace, LogFormat::kJson);
  c.logger->warn("w");
  c.logger->error("e");
  const std::string text = c.text();
  EXPECT_THAT(text, HasSubstr("\"level\":\"warning\""));
  EXPECT_THAT(text, HasSubstr("\"level\":\"error\""));
}

TEST(Logging, TextLineFollowsThePattern) {
  Captured c("planner", Level::info, LogFormat::kText);
  c.logger->info("replanned in {} ms", 12);
  const std::regex shape(
      R"(^\[\d{4}-\d{2}-\d{2} \d{2}:\d{2}:\d{2}\.\d{3}\] )"
      R"(\[info\] \[planner\] replanned in 12 ms\n$)");
  const std::string line = c.text();
  EXPECT_TRUE(std::regex_match(line, shape)) << line;
}

TEST(Logging, EachNodeHasItsOwnLevel) {
  Captured quiet("quiet", Level::warn, LogFormat::kText);
  Captured chatty("chatty", Level::debug, LogFormat::kText);
  quiet.logger->info("hidden");
  quiet.logger->warn("shown");
  chatty.logger->debug("details");
  EXPECT_THAT(quiet.text(), Not(HasSubstr("hidden")));
  EXPECT_THAT(quiet.text(), HasSubstr("shown"));
  EXPECT_THAT(chatty.text(), HasSubstr("details"));
}

TEST(Logging, StderrLoggerIsNamedAfterTheNode) {
  const auto logger = make_logger("imu", Level::off, LogFormat::kJson);
  EXPECT_EQ(logger->name(), "imu");
  EXPECT_EQ(logger->level(), Level::off);
}

TEST(LogLevels, ParseKnownNames) {
  EXPECT_EQ(parse_level("trace"), Level::trace);
  EXPECT_EQ(parse_level("DEBUG"), Level::debug);
  EXPECT_EQ(parse_level("info"), Level::info);
  EXPECT_EQ(parse_level("warn"), Level::warn);
  EXPECT_EQ(parse_level("warning"), Level::warn);
  EXPECT_EQ(parse_level("error"), Level::err);
  EXPECT_EQ(parse_level("critical"), Level::critical);
  EXPECT_EQ(parse_level("off"), Level::off);
}

TEST(LogLevels, UnknownNameIsAnError) {
  try {
    parse_level("loud");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "unknown log level 'loud' (expected one of trace, debug, info, warn, error, "
                 "critical, off)");
  }
  EXPECT_THROW(parse_level(""), std::invalid_argument);
  EXPECT_EQ(parse_log_format("json"), LogFormat::kJson);
  EXPECT_EQ(parse_log_format("text"), LogFormat::kText);
  EXPECT_THROW(parse_log_format("xml"), std::invalid_argument);
}

TEST(LogLevels, SpecGivesPerNodeLevels) {
  const LevelSpec spec = LevelSpec::parse("warn, imu=debug,planner = trace");
  EXPECT_EQ(spec.default_level(), Level::warn);
  EXPECT_EQ(spec.level_for("imu"), Level::debug);
  EXPECT_EQ(spec.level_for("planner"), Level::trace);
  EXPECT_EQ(spec.level_for("locomotion"), Level::warn);
  EXPECT_EQ(LevelSpec::parse("").default_level(), Level::info);
  EXPECT_EQ(LevelSpec::parse("imu=error").level_for("x"), Level::info);
  EXPECT_THROW(LevelSpec::parse("imu=loud"), std::invalid_argument);
  EXPECT_THROW(LevelSpec::parse("=debug"), std::invalid_argument);
}

}  // namespace
}  // namespace felis::node
