// A broken description is refused with "file:line: key: problem", the line being the one to fix.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>

#include "felis/robot/robot_description.h"

namespace felis::robot {
namespace {

std::string cat_text() {
  std::ifstream in(default_robot_description_path());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

int line_of(const std::string& text, std::size_t pos) {
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

// The cat's file with the first `from` (searched after `after`) replaced by `to`; `line` receives
// the line of the replacement.
std::string edited(const std::string& after, const std::string& from, const std::string& to,
                   int* line) {
  std::string text = cat_text();
  const std::size_t start = text.find(after);
  EXPECT_NE(start, std::string::npos) << after;
  const std::size_t pos = text.find(from, start);
  EXPECT_NE(pos, std::string::npos) << from;
  *line = line_of(text, pos);
  return text.replace(pos, from.size(), to);
}

std::string error_of(const std::string& text) {
  try {
    parse_robot_description(text, "felis_cat.yaml");
  } catch (const DescriptionError& e) {
    return e.what();
  }
  return "(accepted)";
}

std::string at(int line, const std::string& rest) {
  return "felis_cat.yaml:" + std::to_string(line) + ": " + rest;
}

TEST(RobotDescriptionErrors, TheShippedFileLoads) {
  EXPECT_NO_THROW(load_default_robot_description());
}

TEST(RobotDescriptionErrors, UnknownKeyNamesTheKeyAndItsLine) {
  int line = 0;
  const std::string text = edited("MX-106:", "stall_torque:", "stall_torqe:", &line);
  const std::string e = error_of(text);
  EXPECT_EQ(e.rfind(at(line, "servo_models.MX-106.stall_torqe: unknown key"), 0), 0u) << e;
}

TEST(RobotDescriptionErrors, MissingKeyPointsAtItsMap) {
  int line = 0;
  const std::string text = edited("  rf_knee:", "    servo: MX-106\n", "", &line);
  const std::string e = error_of(text);
  EXPECT_NE(e.find("joints.rf_knee.servo: missing"), std::string::npos) << e;
  EXPECT_EQ(e.rfind("felis_cat.yaml:", 0), 0u) << e;
}

TEST(RobotDescriptionErrors, NonFiniteAndOutOfRangeValuesAreRefused) {
  int line = 0;
  std::string e = error_of(edited("  head:", "mass: 0.37", "mass: .nan", &line));
  EXPECT_EQ(e, at(line, "links.head.mass: .nan is not a finite number"));
  e = error_of(edited("  head:", "mass: 0.37", "mass: -1", &line));
  EXPECT_EQ(e, at(line, "links.head.mass: -1 out of range (0, 1000]"));
  e = error_of(edited("  lf_knee:", "limits: [-0.3, 2.5]", "limits: [2.5, -0.3]", &line));
  EXPECT_EQ(e, at(line, "joints.lf_knee.limits: lower limit must be < upper limit"));
}

TEST(RobotDescriptionErrors, NonUnitAxisIsRefused) {
  int line = 0;
  const std::string e = error_of(edited("  lh_hip_x:", "axis: [1, 0, 0]", "axis: [1, 0.1, 0]", &line));
  EXPECT_EQ(e, at(line, "joints.lh_hip_x.axis: not a unit vector (norm 1.00499)"));
}

TEST(RobotDescriptionErrors, BrokenCrossReferencesAreRefused) {
  int line = 0;
  std::string e = error_of(edited("  rh_hip_z:", "servo: MX-64", "servo: MX-65", &line));
  EXPECT_EQ(e, at(line, "joints.rh_hip_z.servo: no servo model 'MX-65'"));
  e = error_of(edited("  lf_claw:", "parent: lf_tibia", "parent: lf_tibiae", &line));
  EXPECT_EQ(e, at(line, "joints.lf_claw.parent: no link 'lf_tibiae'"));
  e = error_of(edited("  neck_pitch:", "id: 21,", "id: 3,", &line));
  EXPECT_EQ(e, at(line, "joints.neck_pitch.dynamixel.id: id 3 is used twice"));
  e = error_of(edited("  lf_foot:", "link: lf_tibia", "link: lf_femur", &line));
  EXPECT_NE(e.find("contacts.lf_foot.link: a foot must sit on the link moved by 'lf_knee'"),
            std::string::npos) << e;
}

TEST(RobotDescriptionErrors, DuplicateKeysAreRefused) {
  int line = 0;
  const std::string text = edited("  MX-28:", "    stall_current: 1.4\n",
                                  "    stall_current: 1.4\n    stall_current: 1.5\n", &line);
  EXPECT_EQ(error_of(text), at(line + 1, "servo_models.MX-28.stall_current: given twice"));
}

TEST(RobotDescriptionErrors, ALegWithoutAJointIsRefused) {
  int line = 0;
  const std::string text = edited("  rh_claw:", "  rh_claw:", "  rh_clawx:", &line);
  EXPECT_NE(error_of(text).find("joints: leg 'rh' has no joint 'rh_claw'"), std::string::npos)
      << error_of(text);
}

TEST(RobotDescriptionErrors, PostureOutsideTheLimitsIsRefused) {
  int line = 0;
  const std::string e = error_of(edited("  stand:", "lf_knee: 1.25", "lf_knee: 3.0", &line));
  EXPECT_EQ(e, at(line, "postures.stand.lf_knee: 3 outside the joint limits [-0.3, 2.5]"));
}

TEST(RobotDescriptionErrors, SyntaxErrorGivesItsLine) {
  const std::string e = error_of("schema: felis.robot/1\nname: [unclosed\n");
  EXPECT_EQ(e.rfind("felis_cat.yaml:", 0), 0u) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
}

TEST(RobotDescriptionErrors, MissingFileSaysCannotOpen) {
  try {
    load_robot_description("/nonexistent/robot.yaml");
    FAIL();
  } catch (const DescriptionError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/robot.yaml: cannot open");
  }
}

}  // namespace
}  // namespace felis::robot
