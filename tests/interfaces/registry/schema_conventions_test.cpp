// Conventions of the felis.v1 schemas, checked on the .proto sources (compiled by protoc with
// source info into FELIS_SCHEMA_DESCRIPTOR_SET) and on the generated pool:
//  - every file is proto3 in package felis.v1;
//  - every message, field, enum and enum value carries a comment (unit and frame for fields);
//  - field names are snake_case, message and enum names CamelCase;
//  - every enum starts with <ENUM_NAME>_UNSPECIFIED = 0 and prefixes all its values.
#include <cctype>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>

#include "felis/registry/topic_registry.h"

namespace felis {
namespace {

using google::protobuf::DescriptorProto;
using google::protobuf::EnumDescriptorProto;
using google::protobuf::FileDescriptorProto;
using google::protobuf::FileDescriptorSet;
using google::protobuf::SourceCodeInfo;

// Field numbers of descriptor.proto used in SourceCodeInfo paths.
constexpr int kFileMessageType = 4;
constexpr int kFileEnumType = 5;
constexpr int kMessageField = 2;
constexpr int kMessageNestedType = 3;
constexpr int kMessageEnumType = 4;
constexpr int kEnumValue = 2;

FileDescriptorSet load_descriptor_set() {
  std::ifstream in(FELIS_SCHEMA_DESCRIPTOR_SET, std::ios::binary);
  EXPECT_TRUE(in) << "cannot open " FELIS_SCHEMA_DESCRIPTOR_SET;
  FileDescriptorSet set;
  EXPECT_TRUE(set.ParseFromIstream(&in)) << "cannot parse " FELIS_SCHEMA_DESCRIPTOR_SET;
  return set;
}

std::vector<const FileDescriptorProto*> felis_files(const FileDescriptorSet& set) {
  std::vector<const FileDescriptorProto*> files;
  for (const FileDescriptorProto& f : set.file()) {
    if (f.name().rfind("felis/", 0) == 0) files.push_back(&f);
  }
  return files;
}

bool has_comment(const SourceCodeInfo::Location& loc) {
  auto non_blank = [](const std::string& s) {
    for (char c : s) {
      if (!std::isspace(static_cast<unsigned char>(c))) return true;
    }
    return false;
  };
  return non_blank(loc.leading_comments()) || non_blank(loc.trailing_comments());
}

std::string upper_snake(const std::string& camel) {
  std::string out;
  for (std::size_t i = 0; i < camel.size(); ++i) {
    const auto c = static_cast<unsigned char>(camel[i]);
    if (std::isupper(c) && i > 0) out += '_';
    out += static_cast<char>(std::toupper(c));
  }
  return out;
}

bool is_snake_case(const std::string& s) {
  if (s.empty() || !std::islower(static_cast<unsigned char>(s[0]))) return false;
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (!(std::islower(u) || std::isdigit(u) || c == '_')) return false;
  }
  return true;
}

bool is_camel_case(const std::string& s) {
  if (s.empty() || !std::isupper(static_cast<unsigned char>(s[0]))) return false;
  for (char c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

// Walks one file, reporting elements without a comment or with a badly formed name.
class ConventionChecker {
 public:
  explicit ConventionChecker(const FileDescriptorProto& file) : file_(file) {
    for (const auto& loc : file.source_code_info().location()) {
      locations_[std::vector<int>(loc.path().begin(), loc.path().end())] = &loc;
    }
  }

  std::vector<std::string> run() {
    for (int i = 0; i < file_.message_type_size(); ++i) {
      message(file_.message_type(i), {kFileMessageType, i}, file_.message_type(i).name());
    }
    for (int i = 0; i < file_.enum_type_size(); ++i) {
      enumeration(file_.enum_type(i), {kFileEnumType, i}, file_.enum_type(i).name());
    }
    return problems_;
  }

 private:
  void require_comment(const std::vector<int>& path, const std::string& what) {
    const auto it = locations_.find(path);
    if (it == locations_.end() || !has_comment(*it->second)) {
      problems_.push_back(file_.name() + ": " + what + " has no comment");
    }
  }

  void message(const DescriptorProto& m, std::vector<int> path, const std::string& name) {
    require_comment(path, "message " + name);
    if (!is_camel_case(m.name())) problems_.push_back(name + " is not CamelCase");
    for (int i = 0; i < m.field_size(); ++i) {
      std::vector<int> p = path;
      p.insert(p.end(), {kMessageField, i});
      const std::string field = name + "." + m.field(i).name();
      require_comment(p, "field " + field);
      if (!is_snake_case(m.field(i).name())) problems_.push_back(field + " is not snake_case");
    }
    for (int i = 0; i < m.nested_type_size(); ++i) {
      std::vector<int> p = path;
      p.insert(p.end(), {kMessageNestedType, i});
      message(m.nested_type(i), p, name + "." + m.nested_type(i).name());
    }
    for (int i = 0; i < m.enum_type_size(); ++i) {
      std::vector<int> p = path;
      p.insert(p.end(), {kMessageEnumType, i});
      enumeration(m.enum_type(i), p, name + "." + m.enum_type(i).name());
    }
  }

  void enumeration(const EnumDescriptorProto& e, std::vector<int> path, const std::string& name) {
    require_comment(path, "enum " + name);
    if (!is_camel_case(e.name())) problems_.push_back(name + " is not CamelCase");
    const std::string prefix = upper_snake(e.name()) + "_";
    if (e.value_size() == 0 || e.value(0).number() != 0 ||
        e.value(0).name() != prefix + "UNSPECIFIED") {
      problems_.push_back("enum " + name + " must start with " + prefix + "UNSPECIFIED = 0");
    }
    for (int i = 0; i < e.value_size(); ++i) {
      std::vector<int> p = path;
      p.insert(p.end(), {kEnumValue, i});
      require_comment(p, "enum value " + e.value(i).name());
      if (e.value(i).name().rfind(prefix, 0) != 0) {
        problems_.push_back("enum value " + e.value(i).name() + " lacks prefix " + prefix);
      }
    }
  }

  const FileDescriptorProto& file_;
  std::map<std::vector<int>, const SourceCodeInfo::Location*> locations_;
  std::vector<std::string> problems_;
};

TEST(SchemaConventions, EveryFileIsProto3InPackageFelisV1) {
  const FileDescriptorSet set = load_descriptor_set();
  const auto files = felis_files(set);
  EXPECT_EQ(files.size(), registry::schema_files().size());
  for (const FileDescriptorProto* f : files) {
    EXPECT_EQ(f->syntax(), "proto3") << f->name();
    EXPECT_EQ(f->package(), "felis.v1") << f->name();
  }
}

TEST(SchemaConventions, EveryElementIsCommentedAndNamedConsistently) {
  const FileDescriptorSet set = load_descriptor_set();
  std::vector<std::string> problems;
  for (const FileDescriptorProto* f : felis_files(set)) {
    ASSERT_TRUE(f->has_source_code_info()) << f->name() << ": built without source info";
    for (std::string& p : ConventionChecker(*f).run()) problems.push_back(std::move(p));
  }
  std::ostringstream report;
  for (const std::string& p : problems) report << "\n  " << p;
  EXPECT_TRUE(problems.empty()) << problems.size() << " problems:" << report.str();
}

}  // namespace
}  // namespace felis
