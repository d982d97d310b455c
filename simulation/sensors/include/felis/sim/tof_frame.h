// Renders the quad ToF head straight into the zero-copy frame of the fused cloud
// (felis::ipc::PointCloudFrame, interfaces/ipc). C++20 (frames.h is); C++17 code (the Simbody
// plant) calls QuadTofModel::render with the frame's point array instead.
#pragma once

#include <cstring>
#include <stdexcept>

#include "felis/ipc/frames.h"
#include "felis/sim/tof.h"

namespace felis::sim {

// Fills frame.points, width (224), height (4 x 171: every sensor's rows, NaN for a sensor that
// did not deliver), sensor_mask and header.frame_id ("base_link"). header.stamp_ns, seq and
// checksum are the publisher's. The model's intrinsics must be the frame's 224 x 171.
inline std::uint32_t render_frame(const QuadTofModel& model, const RayScene& scene, const TofInput& input,
                                  QuadTofWorkspace& workspace, ipc::PointCloudFrame& frame) {
  using F = ipc::PointCloudFrame;
  const TofIntrinsics& in = model.params().intrinsics;
  if (in.width != static_cast<int>(F::kSensorWidth) || in.height != static_cast<int>(F::kSensorHeight)) {
    throw std::invalid_argument("render_frame: model intrinsics " + std::to_string(in.width) + " x " +
                                std::to_string(in.height) + " differ from PointCloudFrame's 224 x 171");
  }
  static_assert(sizeof(ipc::PointXyz) == 3 * sizeof(float));
  const std::uint32_t mask = model.render(scene, input, workspace, reinterpret_cast<float*>(frame.points));
  frame.width = F::kSensorWidth;
  frame.height = F::kSensors * F::kSensorHeight;
  frame.sensor_mask = mask;
  std::memset(frame.header.frame_id, 0, sizeof(frame.header.frame_id));
  std::memcpy(frame.header.frame_id, "base_link", 9);
  return mask;
}

}  // namespace felis::sim
