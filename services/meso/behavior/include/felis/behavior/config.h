// PathFollowerParams from a YAML parameter file, declared once as a node::ParamSchema so that the
// behaviour service's --help, `felis sim run --motion navigate --behavior-params` and the tests
// read the same keys. Errors are node::ConfigError "<file>:<line>: <key>: <problem>".
//
// Keys: cruise_speed, min_speed, lookahead, heading_gain, max_turning_rate, slow_down_angle,
// max_cross_track, pose_timeout, arrival_tolerance (m, m/s, rad/s, s), and
// references.speed_stimulus / references.sagittal_speed / references.max_turning_rate: the
// walking references as three lists of equal length.
#pragma once

#include <filesystem>

#include "felis/behavior/path_follower.h"
#include "felis/node/params.h"

namespace felis::behavior {

void declare_path_follower_params(node::ParamSchema& schema);
// Throws node::ConfigError (`source` names the file).
PathFollowerParams path_follower_params_from(const node::Params& params, const std::string& source);
PathFollowerParams load_path_follower_params(const std::filesystem::path& yaml_file);

}  // namespace felis::behavior
