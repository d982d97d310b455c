#include "felis/behavior/config.h"

#include <stdexcept>
#include <string>
#include <vector>

namespace felis::behavior {

using node::Range;

void declare_path_follower_params(node::ParamSchema& s) {
  const PathFollowerParams d;
  s.add_double("cruise_speed", d.cruise_speed, Range::positive(), "m/s", "Sagittal speed on a straight path");
  s.add_double("min_speed", d.min_speed, Range::positive(), "m/s", "Slowest walk while steering hard");
  s.add_double("lookahead", d.lookahead, Range::positive(), "m", "Pure-pursuit point ahead along the path");
  s.add_double("heading_gain", d.heading_gain, Range::positive(), "1/s", "Turning rate per rad of heading error");
  s.add_double("max_turning_rate", d.max_turning_rate, Range::positive(), "rad/s", "Largest commanded turning rate");
  s.add_double("slow_down_angle", d.slow_down_angle, Range::positive(), "rad",
               "Heading error above which the speed falls (to min_speed at twice it)");
  s.add_double("max_cross_track", d.max_cross_track, Range::positive(), "m", "Farther off the path: stand, replan");
  s.add_double("pose_timeout", d.pose_timeout, Range::positive(), "s", "No pose for longer: stand");
  s.add_double("arrival_tolerance", d.arrival_tolerance, Range::positive(), "m",
               "Distance to the path's end that counts as arrived (the goal's tolerance if smaller)");
  s.add_double("start_delay", d.start_delay, Range::at_least(0), "s",
               "Standing from the first step before walking (the pose estimate calibrates its gyro)");
  std::vector<double> stim, speed, turn;
  for (const auto& r : d.references) {
    stim.push_back(r.speed_stimulus);
    speed.push_back(r.sagittal_speed);
    turn.push_back(r.max_turning_rate);
  }
  s.add_double_list("references.speed_stimulus", stim, Range::positive(), std::nullopt, "", "S_STIM of each walking reference");
  s.add_double_list("references.sagittal_speed", speed, Range::positive(), std::nullopt, "m/s", "Its straight-walk speed");
  s.add_double_list("references.max_turning_rate", turn, Range::at_least(0), std::nullopt, "rad/s", "Its largest turning rate");
}

PathFollowerParams path_follower_params_from(const node::Params& p, const std::string& source) {
  PathFollowerParams f;
  f.cruise_speed = p.get_double("cruise_speed");
  f.min_speed = p.get_double("min_speed");
  f.lookahead = p.get_double("lookahead");
  f.heading_gain = p.get_double("heading_gain");
  f.max_turning_rate = p.get_double("max_turning_rate");
  f.slow_down_angle = p.get_double("slow_down_angle");
  f.max_cross_track = p.get_double("max_cross_track");
  f.pose_timeout = p.get_double("pose_timeout");
  f.arrival_tolerance = p.get_double("arrival_tolerance");
  f.start_delay = p.get_double("start_delay");
  const auto& stim = p.get_double_list("references.speed_stimulus");
  const auto& speed = p.get_double_list("references.sagittal_speed");
  const auto& turn = p.get_double_list("references.max_turning_rate");
  if (stim.size() != speed.size() || stim.size() != turn.size()) {
    throw node::ConfigError(source, 0, "references",
                            "speed_stimulus, sagittal_speed and max_turning_rate differ in length (" +
                                std::to_string(stim.size()) + ", " + std::to_string(speed.size()) + ", " +
                                std::to_string(turn.size()) + ")");
  }
  f.references.clear();
  for (std::size_t i = 0; i < stim.size(); ++i) f.references.push_back({stim[i], speed[i], turn[i]});
  try {
    validate(f);
  } catch (const std::invalid_argument& e) {
    throw node::ConfigError(source, 0, "", e.what());
  }
  return f;
}

PathFollowerParams load_path_follower_params(const std::filesystem::path& yaml_file) {
  node::ParamSchema schema("path_follower");
  declare_path_follower_params(schema);
  return path_follower_params_from(node::load_params(schema, yaml_file), yaml_file.string());
}

}  // namespace felis::behavior
