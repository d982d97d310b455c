// JSON lines of a benchmark parsed into google::protobuf::Struct (protobuf's JSON parser).
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

namespace felis::testing {

// Runs a shell command, appends its stdout (stderr dropped) to *out; its exit code, -1 if it did
// not exit.
inline int run_command(const std::string& cmd, std::string* out) {
  FILE* p = popen((cmd + " 2>/dev/null").c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out->append(buf, n);
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline std::vector<google::protobuf::Struct> parse_json_lines(const std::string& text) {
  std::vector<google::protobuf::Struct> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    google::protobuf::Struct s;
    const auto status = google::protobuf::util::JsonStringToMessage(line, &s);
    EXPECT_TRUE(status.ok()) << status.ToString() << " in: " << line;
    out.push_back(std::move(s));
  }
  return out;
}

inline const google::protobuf::Value& field(const google::protobuf::Struct& s, const std::string& key) {
  static const google::protobuf::Value kNull;
  const auto it = s.fields().find(key);
  EXPECT_NE(it, s.fields().end()) << "missing field " << key;
  return it == s.fields().end() ? kNull : it->second;
}

inline std::string record_of(const google::protobuf::Struct& s) {
  const auto it = s.fields().find("record");
  return it == s.fields().end() ? "" : it->second.string_value();
}

}  // namespace felis::testing
