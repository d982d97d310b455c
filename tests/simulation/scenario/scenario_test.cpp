// Scenario files: every library file loads and builds its world; each class of bad input yields
// its exact "<file>:<line>: <key>: <problem>"; worlds and scores follow the file.
#include "felis/sim/scenario.h"

#include <cmath>
#include <filesystem>
#include <set>
#include <string>

#include <gtest/gtest.h>

namespace felis::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

const std::filesystem::path kLibrary = FELIS_SCENARIO_DIR;

// The error message of parsing `yaml` as bad.yaml ("" when it parses).
std::string error_of(const std::string& yaml) {
  try {
    parse_scenario(yaml, "bad.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

const char* kMinimal = "seed: 1\nduration: 10\nworld: {kind: flat}\n";

TEST(ScenarioLibrary, EveryFileLoadsAndBuildsItsWorld) {
  std::set<std::string> names;
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kLibrary)) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    SCOPED_TRACE(entry.path().string());
    const Scenario s = load_scenario(entry.path());
    EXPECT_EQ(s.name, entry.path().stem().string());  // names match file names
    EXPECT_TRUE(names.insert(s.name).second);
    EXPECT_FALSE(s.description.empty());
    EXPECT_GT(s.duration, 0);
    const World w = build_world(s);
    EXPECT_NO_THROW(validate(w));
    for (std::size_t i = 1; i < s.events.size(); ++i) EXPECT_LE(s.events[i - 1].at, s.events[i].at);
    // Every criterion in the library is checkable: a goal when one is required, a fall rule.
    if (s.success.reach_goal) {
      EXPECT_TRUE(s.goal.has_value());
    }
    EXPECT_TRUE(s.success.no_fall.has_value());
    // The start is on the ground of the world (within its height field, if any).
    if (w.ground.kind == Ground::Kind::kHeightField) {
      EXPECT_GE(s.start.x, w.ground.field.x_min);
      EXPECT_LE(s.start.x, w.ground.field.x_max());
      if (s.goal) {
        EXPECT_GE(s.goal->x, w.ground.field.x_min);
        EXPECT_LE(s.goal->x, w.ground.field.x_max());
        EXPECT_GE(s.goal->y, w.ground.field.y_min);
        EXPECT_LE(s.goal->y, w.ground.field.y_max());
      }
    }
  }
  EXPECT_GE(files, 12);
  // The library covers what SPEC §5 and the thesis ask for.
  for (const char* n : {"default", "flat_walk", "uphill_20deg", "downhill_20deg", "rough_terrain", "obstacle_flat",
                        "obstacle_uphill", "obstacle_downhill", "leg_injury", "planning_terrain", "ladder_climb"}) {
    EXPECT_TRUE(names.count(n)) << n;
  }
}

TEST(ScenarioLibrary, DefaultIsRoughGroundSuddenObstacleAndAPlannedRoute) {
  const Scenario s = load_scenario(kLibrary / "default.yaml");
  EXPECT_EQ(s.world.kind, WorldKind::kRough);
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.world.rough.seed, 42u);  // defaults to the scenario seed
  ASSERT_TRUE(s.goal);
  EXPECT_TRUE(s.success.reach_goal);
  ASSERT_EQ(s.events.size(), 1u);
  const auto& o = std::get<ObstacleAppears>(s.events[0].what);
  EXPECT_EQ(o.box.cuboid, "cuboid_300x200x40");
  EXPECT_DOUBLE_EQ(*o.box.appears_at, 6.0);
  EXPECT_TRUE(o.box.relative_to_robot);  // 1.4 m ahead of the robot wherever it is at 6 s
  const World w = build_world(s);
  // The obstacle is a timed box of the world, resting on the rough ground (until it appears, 1.4 m
  // ahead of the start pose).
  const Box* b = nullptr;
  for (const Box& x : w.boxes) {
    if (x.name == "cuboid_300x200x40") b = &x;
  }
  ASSERT_NE(b, nullptr);
  EXPECT_FALSE(b->is_present(5.9));
  EXPECT_TRUE(b->is_present(6.0));
  EXPECT_NEAR(b->pose.translation().z(), w.ground.height(1.4, 0.0) + 0.02 * w.ground.normal(1.4, 0).z(), 1e-9);
  // The barrier stands on the straight line to the goal.
  EXPECT_GT(support_height(w, 4.0, 0.0, 0.0), 0.5);
}

TEST(ScenarioLibrary, ThesisGeometryInTheFiles) {
  const Scenario ladder = load_scenario(kLibrary / "ladder_climb.yaml");
  EXPECT_EQ(ladder.world.ladder.rungs, 4);
  EXPECT_DOUBLE_EQ(ladder.world.ladder.rung_spacing, 0.18);
  EXPECT_DOUBLE_EQ(ladder.world.ladder.top_height, 0.71);
  EXPECT_DOUBLE_EQ(*ladder.goal->z, 0.71);
  const Scenario up = load_scenario(kLibrary / "uphill_20deg.yaml");
  EXPECT_NEAR(up.world.slope, 20 * kDeg, 1e-15);
  const Scenario down = load_scenario(kLibrary / "obstacle_downhill.yaml");
  EXPECT_NEAR(down.world.slope, -20 * kDeg, 1e-15);
  ASSERT_EQ(down.events.size(), 3u);
  EXPECT_EQ(std::get<ObstacleAppears>(down.events[2].what).box.cuboid, "cuboid_600x200x45");
  const Scenario injury = load_scenario(kLibrary / "leg_injury.yaml");
  const auto& leg = std::get<LegInjured>(injury.events.at(0).what);
  EXPECT_EQ(leg.leg, "lf");
  EXPECT_EQ(leg.mode, InjuryKind::kLimp);
  EXPECT_STREQ(kind_name(injury.events[0]), "leg_injured");
  const Scenario plan = load_scenario(kLibrary / "planning_terrain.yaml");
  EXPECT_DOUBLE_EQ(plan.start.x, 0.5 * 0.5);   // unit (0.5, 11)
  EXPECT_DOUBLE_EQ(plan.start.y, 11 * 0.5);
  EXPECT_DOUBLE_EQ(plan.goal->x, 11 * 0.5);    // unit (11, 1)
  EXPECT_DOUBLE_EQ(plan.goal->y, 1 * 0.5);
}

TEST(ScenarioParse, MinimalFileAndDefaults) {
  const Scenario s = parse_scenario(kMinimal, "dir/minimal.yaml");
  EXPECT_EQ(s.name, "minimal");
  EXPECT_EQ(s.seed, 1u);
  EXPECT_DOUBLE_EQ(s.duration, 10);
  EXPECT_DOUBLE_EQ(s.control_period, 0.005);
  EXPECT_EQ(s.world.kind, WorldKind::kFlat);
  EXPECT_DOUBLE_EQ(s.world.mu_static, 0.9);
  EXPECT_DOUBLE_EQ(s.world.mu_dynamic, 0.7);
  EXPECT_FALSE(s.goal);
  EXPECT_TRUE(s.events.empty());
  EXPECT_FALSE(s.success.no_fall);
}

TEST(ScenarioParse, EventsAreSortedAndCarryTheirFields) {
  const Scenario s = parse_scenario(std::string(kMinimal) +
                                        "events:\n"
                                        "  - {at: 5, kind: sensor_dropout, sensor: tof_2, duration: 1.5}\n"
                                        "  - {at: 2, kind: leg_injured, leg: rh, mode: weak, factor: 0.25}\n"
                                        "  - at: 3\n"
                                        "    kind: obstacle_appears\n"
                                        "    box: {name: crate, size: [0.3, 0.2, 0.1]}\n"
                                        "    pose: {x: 1, y: -0.5, z: 0.3, yaw_deg: 45}\n",
                                    "ev.yaml");
  ASSERT_EQ(s.events.size(), 3u);
  EXPECT_DOUBLE_EQ(s.events[0].at, 2);
  EXPECT_EQ(s.events[0].line, 6);
  const auto& leg = std::get<LegInjured>(s.events[0].what);
  EXPECT_EQ(leg.mode, InjuryKind::kWeak);
  EXPECT_DOUBLE_EQ(leg.factor, 0.25);
  const auto& box = std::get<ObstacleAppears>(s.events[1].what).box;
  EXPECT_EQ(box.name, "crate");
  EXPECT_TRUE(box.cuboid.empty());
  EXPECT_DOUBLE_EQ(*box.z, 0.3);
  EXPECT_NEAR(box.yaw, kPi / 4, 1e-15);
  const auto& drop = std::get<SensorDropout>(s.events[2].what);
  EXPECT_EQ(drop.sensor, "tof_2");
  EXPECT_DOUBLE_EQ(drop.duration, 1.5);
  const World w = build_world(s);
  ASSERT_EQ(w.boxes.size(), 1u);
  EXPECT_NEAR((w.boxes[0].pose.translation() - Eigen::Vector3d(1, -0.5, 0.3)).norm(), 0, 1e-15);
  EXPECT_DOUBLE_EQ(*w.boxes[0].appears_at, 3.0);
}

// Each class of bad input, with its exact message.
TEST(ScenarioErrors, UnknownKey) {
  EXPECT_EQ(error_of("seed: 1\nduration: 10\nworld: {kind: flat}\nvelocity: 3\n"), "bad.yaml:4: velocity: unknown key");
  EXPECT_EQ(error_of("seed: 1\nduratoin: 10\nworld: {kind: flat}\n"),
            "bad.yaml:2: duratoin: unknown key (did you mean 'duration'?)");
  EXPECT_EQ(error_of("seed: 1\nduration: 10\nworld:\n  kind: rough\n  amplitud: 0.1\n"),
            "bad.yaml:5: world.amplitud: unknown key (did you mean 'amplitude'?)");
  // A key of another kind.
  EXPECT_EQ(error_of("seed: 1\nduration: 10\nworld:\n  kind: flat\n  amplitude: 0.1\n"),
            "bad.yaml:5: world.amplitude: not a key of world kind flat");
  EXPECT_EQ(error_of(std::string(kMinimal) + "events:\n  - {at: 1, kind: leg_injured, leg: lf, mode: limp, sensor: imu}\n"),
            "bad.yaml:5: events[0].sensor: not a key of event kind leg_injured");
  EXPECT_EQ(error_of("seed: 1\nseed: 2\nduration: 10\nworld: {kind: flat}\n"), "bad.yaml:2: seed: duplicate key");
}

TEST(ScenarioErrors, WrongType) {
  EXPECT_EQ(error_of("seed: 1\nduration: fast\nworld: {kind: flat}\n"),
            "bad.yaml:2: duration: expected a number, got \"fast\"");
  EXPECT_EQ(error_of("seed: 1\nduration: \"10\"\nworld: {kind: flat}\n"),
            "bad.yaml:2: duration: expected a number, got \"10\" (quoted)");
  EXPECT_EQ(error_of("seed: -3\nduration: 10\nworld: {kind: flat}\n"),
            "bad.yaml:1: seed: expected an unsigned integer, got \"-3\"");
  EXPECT_EQ(error_of("seed: 1\nduration: 10\nworld: flat\n"), "bad.yaml:3: world: expected a map, got \"flat\"");
  EXPECT_EQ(error_of(std::string(kMinimal) + "events: {at: 1}\n"), "bad.yaml:4: events: expected a list, got a map");
  EXPECT_EQ(error_of(std::string(kMinimal) + "goal: {x: 1, y: 0}\nsuccess: {reach_goal: yes}\n"),
            "bad.yaml:5: success.reach_goal: expected true or false, got \"yes\"");
  EXPECT_EQ(error_of("seed: 1\nduration: 10\nworld: {kind: rough, octaves: 2.5}\n"),
            "bad.yaml:3: world.octaves: expected an integer, got \"2.5\"");
  EXPECT_EQ(error_of("- 1\n- 2\n"), "bad.yaml:1: (document): expected a map, got a list");
}

TEST(ScenarioErrors, OutOfRange) {
  EXPECT_EQ(error_of("seed: 1\nduration: 10\nworld: {kind: slope, angle_deg: 25}\n"),
            "bad.yaml:3: world.angle_deg: 25 out of range [-20, 20]");
  EXPECT_EQ(error_of("seed: 1\nduration: 0\nworld: {kind: flat}\n"), "bad.yaml:2: duration: 0 out of range (0, 3600]");
  EXPECT_EQ(error_of(std::string(kMinimal) + "events:\n  - {at: 12, kind: sensor_dropout, sensor: imu, duration: 1}\n"),
            "bad.yaml:5: events[0].at: 12 out of range [0, 10]");
  EXPECT_EQ(error_of(std::string(kMinimal) + "events:\n  - {at: 1, kind: leg_injured, leg: lf, mode: weak, factor: 1.5}\n"),
            "bad.yaml:5: events[0].factor: 1.5 out of range (0, 1)");
  EXPECT_EQ(error_of("seed: 1\nduration: 10\nworld:\n  kind: flat\n  mu_static: 0.5\n  mu_dynamic: 0.6\n"),
            "bad.yaml:6: world.mu_dynamic: 0.6 exceeds mu_static 0.5");
  EXPECT_EQ(error_of(std::string(kMinimal) + "events:\n  - {at: 1, kind: leg_injured, leg: lf, mode: limp, factor: 0.2}\n"),
            "bad.yaml:5: events[0].factor: only used with mode weak (a limp leg has no torque left)");
}

TEST(ScenarioErrors, MissingRequiredKey) {
  EXPECT_EQ(error_of("duration: 10\nworld: {kind: flat}\n"), "bad.yaml:1: seed: missing required key");
  EXPECT_EQ(error_of("seed: 1\nduration: 10\nworld:\n  mu_static: 0.8\n"), "bad.yaml:3: world.kind: missing required key");
  EXPECT_EQ(error_of("seed: 1\nduration: 10\nworld: {kind: slope}\n"), "bad.yaml:3: world.angle_deg: missing required key");
  EXPECT_EQ(error_of(std::string(kMinimal) + "events:\n  - at: 1\n    kind: obstacle_appears\n    box: cuboid_300x200x40\n"),
            "bad.yaml:5: events[0].pose: missing required key");
  EXPECT_EQ(error_of(std::string(kMinimal) + "events:\n  - {at: 1, kind: leg_injured, leg: lf, mode: weak}\n"),
            "bad.yaml:5: events[0].factor: missing required key");
  EXPECT_EQ(error_of(std::string(kMinimal) + "goal: {x: 1}\n"), "bad.yaml:4: goal.y: missing required key");
  EXPECT_EQ(error_of(""), "bad.yaml:1: (document): empty: expected a map with seed, duration and world");
}

TEST(ScenarioErrors, UnknownEventKindAndOtherNames) {
  EXPECT_EQ(error_of(std::string(kMinimal) + "events:\n  - {at: 1, kind: explode}\n"),
            "bad.yaml:5: events[0].kind: unknown event kind \"explode\" (expected obstacle_appears, leg_injured or "
            "sensor_dropout)");
  EXPECT_EQ(error_of("seed: 1\nduration: 10\nworld: {kind: moon}\n"),
            "bad.yaml:3: world.kind: unknown world kind \"moon\" (expected flat, slope, rough, planning or ladder)");
  EXPECT_EQ(error_of(std::string(kMinimal) + "events:\n  - {at: 1, kind: leg_injured, leg: front, mode: limp}\n"),
            "bad.yaml:5: events[0].leg: unknown leg \"front\" (expected lf, rf, lh or rh)");
  EXPECT_EQ(error_of(std::string(kMinimal) +
                     "events:\n  - {at: 1, kind: obstacle_appears, box: cuboid_1x1x1, pose: {x: 1, y: 0}}\n"),
            "bad.yaml:5: events[0].box: unknown cuboid \"cuboid_1x1x1\" (catalogue: cuboid_700x230x40, "
            "cuboid_300x200x40, cuboid_500x140x45, cuboid_200x100x50, cuboid_600x200x45; or an inline {name, size})");
}

TEST(ScenarioErrors, CrossFieldChecks) {
  EXPECT_EQ(error_of(std::string(kMinimal) + "success: {reach_goal: true}\n"),
            "bad.yaml:4: success.reach_goal: needs a goal");
  EXPECT_EQ(error_of(std::string(kMinimal) +
                     "events:\n"
                     "  - {at: 1, kind: obstacle_appears, box: cuboid_300x200x40, pose: {x: 1, y: 0}}\n"
                     "  - {at: 2, kind: obstacle_appears, box: cuboid_300x200x40, pose: {x: 2, y: 0}}\n"),
            "bad.yaml:6: events[1].box: box name \"cuboid_300x200x40\" already used (line 5)");
  EXPECT_EQ(error_of("seed: 1\nduration: 10\nworld:\n  kind: ladder\n  boxes:\n"
                     "    - {box: {name: upper_floor, size: [1, 1, 1]}, pose: {x: 3, y: 0}}\n"),
            "bad.yaml:6: world.boxes[0].name: box name \"upper_floor\" is used by world kind ladder");
  // A second identical cuboid is fine with its own name.
  EXPECT_EQ(error_of(std::string(kMinimal) +
                     "events:\n"
                     "  - {at: 1, kind: obstacle_appears, box: cuboid_300x200x40, pose: {x: 1, y: 0}}\n"
                     "  - {at: 2, kind: obstacle_appears, box: cuboid_300x200x40, name: second, pose: {x: 2, y: 0}}\n"),
            "");
}

TEST(ScenarioParse, AnObstacleRelativeToTheRobotIsPlacedInItsHeadingFrame) {
  const Scenario s = parse_scenario(std::string(kMinimal) +
                                        "start: {x: 1, y: 2, yaw_deg: 90}\n"
                                        "events:\n"
                                        "  - {at: 1, kind: obstacle_appears, box: cuboid_300x200x40, pose: {x: 1.4, y: 0.1, yaw_deg: 30},"
                                        " relative_to: robot}\n"
                                        "  - {at: 2, kind: obstacle_appears, box: cuboid_200x100x50, pose: {x: 3, y: 0}, relative_to: world}\n",
                                    "rel.yaml");
  const auto& rel = std::get<ObstacleAppears>(s.events[0].what).box;
  EXPECT_TRUE(rel.relative_to_robot);
  EXPECT_FALSE(std::get<ObstacleAppears>(s.events[1].what).box.relative_to_robot);
  // 1.4 m ahead of a robot at (1, 2) facing +y, 0.1 m to its left: (0.9, 3.4), turned 120 deg.
  const World w = build_world(s);
  EXPECT_NEAR(w.boxes[0].pose.translation().x(), 0.9, 1e-12);
  EXPECT_NEAR(w.boxes[0].pose.translation().y(), 3.4, 1e-12);
  const Eigen::Vector3d axis = w.boxes[0].pose.linear().col(0);
  EXPECT_NEAR(std::atan2(axis.y(), axis.x()), 120 * kDeg, 1e-9);
  const Box later = place_box(w, rel, -1, 0, 0);  // where the runner puts it for a robot at (-1, 0) facing +x
  EXPECT_NEAR(later.pose.translation().x(), 0.4, 1e-12);
  EXPECT_NEAR(later.pose.translation().y(), 0.1, 1e-12);
  EXPECT_NEAR(w.boxes[1].pose.translation().x(), 3, 1e-12);
}

TEST(ScenarioErrors, RelativeToTakesWorldOrRobotAndNoHeight) {
  EXPECT_EQ(error_of(std::string(kMinimal) +
                     "events:\n  - {at: 1, kind: obstacle_appears, box: cuboid_300x200x40, pose: {x: 1, y: 0}, relative_to: goal}\n"),
            "bad.yaml:5: events[0].relative_to: unknown placement frame \"goal\" (expected world or robot)");
  EXPECT_EQ(error_of(std::string(kMinimal) +
                     "events:\n  - {at: 1, kind: obstacle_appears, box: cuboid_300x200x40, pose: {x: 1, y: 0, z: 0.1},"
                     " relative_to: robot}\n"),
            "bad.yaml:5: events[0].pose.z: not allowed with relative_to: robot (the box rests on the ground ahead of the robot)");
  // World boxes stand where the file says: only an event's box can be placed relative to the robot.
  EXPECT_EQ(error_of("seed: 1\nduration: 10\nworld:\n  kind: flat\n  boxes:\n"
                     "    - {box: cuboid_300x200x40, pose: {x: 1, y: 0}, relative_to: robot}\n"),
            "bad.yaml:6: world.boxes[0].relative_to: unknown key");
}

TEST(ScenarioErrors, FilesAndSyntax) {
  try {
    load_scenario("/nonexistent/none.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/none.yaml:0: (file): cannot open");
  }
  const std::string syntax = error_of("seed: 1\nduration: [10\n");
  EXPECT_EQ(syntax.rfind("bad.yaml:", 0), 0u);
  EXPECT_NE(syntax.find(": (yaml): syntax error: "), std::string::npos);
  try {
    parse_scenario("seed: 1\nduration: 10\nworld: {kind: slope, angle_deg: 30}\n", "f.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file, "f.yaml");
    EXPECT_EQ(e.line, 3);
    EXPECT_EQ(e.key, "world.angle_deg");
    EXPECT_EQ(e.problem, "30 out of range [-20, 20]");
  }
}

// --- Scoring ---------------------------------------------------------------------------------

std::vector<BaseSample> straight_walk(double speed, double seconds, double height, double yaw_rate = 0) {
  std::vector<BaseSample> out;
  for (int i = 0; i * 0.1 <= seconds + 1e-9; ++i) {
    const double t = i * 0.1;
    BaseSample b;
    b.t = t;
    b.position = {speed * t, 0.0, height};
    b.orientation = Eigen::AngleAxisd(yaw_rate * t, Eigen::Vector3d::UnitZ());
    out.push_back(b);
  }
  return out;
}

TEST(ScenarioEvaluate, ScoresEachCriterion) {
  const Scenario s = parse_scenario(std::string(kMinimal) +
                                        "goal: {x: 2, y: 0, tolerance: 0.2}\n"
                                        "success:\n"
                                        "  reach_goal: true\n"
                                        "  max_time_to_goal: 9\n"
                                        "  no_fall: {min_base_height: 0.15, max_tilt_deg: 30}\n"
                                        "  min_distance: 1.5\n"
                                        "  max_heading_drift_deg: 10\n",
                                    "score.yaml");
  const World w = build_world(s);
  const ScenarioOutcome ok = evaluate(s, w, straight_walk(0.25, 10, 0.3));
  EXPECT_TRUE(ok.success) << (ok.failures.empty() ? "" : ok.failures[0]);
  EXPECT_TRUE(ok.reached_goal);
  EXPECT_NEAR(*ok.time_to_goal, 7.2, 0.05);  // 1.8 m at 0.25 m/s
  EXPECT_NEAR(ok.distance, 2.5, 1e-9);
  EXPECT_NEAR(ok.path_length, 2.5, 1e-9);
  EXPECT_FALSE(ok.fell);

  const ScenarioOutcome slow = evaluate(s, w, straight_walk(0.1, 10, 0.3));
  EXPECT_FALSE(slow.success);
  ASSERT_EQ(slow.failures.size(), 2u);
  EXPECT_EQ(slow.failures[0], "reach_goal: not within 0.2 m of the goal (1 m at the end)");
  EXPECT_EQ(slow.failures[1], "min_distance: 1 m < 1.5 m");

  const ScenarioOutcome turning = evaluate(s, w, straight_walk(0.25, 10, 0.3, 2 * kDeg));
  EXPECT_FALSE(turning.success);
  EXPECT_NEAR(turning.max_heading_drift, 20 * kDeg, 1e-9);
  EXPECT_EQ(turning.failures.back(), "max_heading_drift: 20 deg > 10 deg");

  auto fallen = straight_walk(0.25, 10, 0.3);
  for (auto& b : fallen) {
    if (b.t > 4) b.position.z() = 0.1;
  }
  const ScenarioOutcome fell = evaluate(s, w, fallen);
  EXPECT_TRUE(fell.fell);
  EXPECT_NEAR(*fell.fall_time, 4.1, 0.05);
  EXPECT_FALSE(fell.reached_goal);  // reaching the goal after a fall does not count
  EXPECT_FALSE(fell.success);
}

TEST(ScenarioEvaluate, LadderGoalNeedsTheUpperFloor) {
  const Scenario s = load_scenario(kLibrary / "ladder_climb.yaml");
  const World w = build_world(s);
  std::vector<BaseSample> under;  // at the goal's x, y but on the ground: impossible here, the
  BaseSample b;                   // platform is solid, so a base at z 0.3 is inside it: support 0.71
  b.t = 1;
  b.position = {1.6, 0.0, 0.71 + 0.3};
  under.push_back(b);
  const ScenarioOutcome on = evaluate(s, w, under);
  EXPECT_TRUE(on.reached_goal);
  b.position = {0.5, 0.0, 0.3};  // still on the ground in front of the ladder
  const ScenarioOutcome before = evaluate(s, w, {b});
  EXPECT_FALSE(before.reached_goal);
}

TEST(ScenarioParse, WalkingProvisionRampsTheSpeedStimulusUpToItsMaximum) {
  const Scenario s = parse_scenario(std::string(kMinimal) + "walking_provision: {speed_stimulus: 0.5, ramp: 0.25, max: 1.5}\n",
                                    "ramp.yaml");
  ASSERT_TRUE(s.walking_provision);
  EXPECT_DOUBLE_EQ(s.walking_provision->speed_stimulus_at(0), 0.5);
  EXPECT_DOUBLE_EQ(s.walking_provision->speed_stimulus_at(2), 1.0);
  EXPECT_DOUBLE_EQ(s.walking_provision->speed_stimulus_at(9), 1.5);
  EXPECT_DOUBLE_EQ(s.walking_provision->direction, 0);
  EXPECT_FALSE(parse_scenario(kMinimal, "none.yaml").walking_provision);
}

TEST(ScenarioErrors, WalkingProvisionWithABadRangeOrKeyNamesItsLine) {
  EXPECT_EQ(error_of(std::string(kMinimal) + "walking_provision: {speed_stimulus: 2, max: 1}\n"),
            "bad.yaml:4: walking_provision.max: 1 is below speed_stimulus 2");
  EXPECT_EQ(error_of(std::string(kMinimal) + "walking_provision: {speed_stimulus: -1}\n"),
            "bad.yaml:4: walking_provision.speed_stimulus: -1 out of range [0, 10]");
  EXPECT_NE(error_of(std::string(kMinimal) + "walking_provision: {speed: 1}\n").find("walking_provision.speed: unknown key"),
            std::string::npos);
}


// `--seed` / felis_sim's `seed`: the scenario as if its file said that seed; rough ground without a
// seed of its own is regrown from it, one with its own seed stays.
TEST(ScenarioParse, ReseedChangesTheRoughGroundUnlessTheWorldGivesItsSeed) {
  const std::string inherited = "seed: 42\nduration: 1\nworld: {kind: rough, amplitude: 0.03}\n";
  Scenario s = parse_scenario(inherited, "t.yaml");
  EXPECT_EQ(s.world.rough.seed, 42u);
  reseed(s, 301);
  EXPECT_EQ(s.seed, 301u);
  EXPECT_EQ(s.world.rough.seed, 301u);
  const World a = build_world(s), b = build_world(parse_scenario("seed: 301\nduration: 1\nworld: {kind: rough, amplitude: 0.03}\n", "t.yaml"));
  EXPECT_EQ(a.ground.height(1.3, -0.7), b.ground.height(1.3, -0.7));
  const World was = build_world(parse_scenario(inherited, "t.yaml"));
  EXPECT_NE(a.ground.height(1.3, -0.7), was.ground.height(1.3, -0.7));
  Scenario own = parse_scenario("seed: 42\nduration: 1\nworld: {kind: rough, amplitude: 0.03, seed: 7}\n", "t.yaml");
  reseed(own, 301);
  EXPECT_EQ(own.seed, 301u);
  EXPECT_EQ(own.world.rough.seed, 7u);
}

}  // namespace
}  // namespace felis::sim
