#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

namespace felis::ipc {

// Plain frames travel zero-copy (data-sharing): fixed layout, no pointers, no padding. Fast DDS
// places a loaned sample 4 bytes after an 8-byte-aligned boundary (behind the encapsulation
// header), so frames are packed to 4-byte alignment: every member is then naturally aligned.
// fastddsgen's is_plain() would ignore padding; here every layout is checked by static_assert.
#pragma pack(push, 4)

struct FrameHeader {
  std::int64_t stamp_ns;  // clock time of the measurement
  std::uint64_t seq;      // per-publisher sequence number
  char frame_id[32];      // NUL-terminated REP-105 frame name
  std::uint64_t checksum; // frame_checksum() of the payload, 0 when not computed
  std::uint64_t reserved;
};
static_assert(sizeof(FrameHeader) == 64 && alignof(FrameHeader) == 4);

struct PointXyz {
  float x, y, z;  // m
};
static_assert(sizeof(PointXyz) == 12);

// The fused cloud of the quad time-of-flight head (Th. Table A.3: 4 pico flexx, 224 x 171 each).
// Organised: sensor s fills rows [s*171, (s+1)*171); a dropout is NaN in all three coordinates.
struct PointCloudFrame {
  static constexpr const char* kTypeName = "felis::ipc::PointCloudFrame";
  static constexpr std::uint32_t kSensors = 4;
  static constexpr std::uint32_t kSensorWidth = 224;
  static constexpr std::uint32_t kSensorHeight = 171;
  static constexpr std::uint32_t kMaxPoints = kSensors * kSensorWidth * kSensorHeight;

  FrameHeader header;       // frame_id "base_link"
  std::uint32_t width;      // points per row (224)
  std::uint32_t height;     // rows in use (171 per active sensor)
  std::uint32_t sensor_mask;// bit s set: sensor s delivered this frame
  float neck_angle;         // rad, the neck's encoder reading the head pose was taken from; NaN: not known
  PointXyz points[kMaxPoints];  // base_link, m; first width*height are meaningful

  std::size_t point_count() const { return std::size_t{width} * height; }
};
static_assert(sizeof(PointCloudFrame) ==
              sizeof(FrameHeader) + 3 * sizeof(std::uint32_t) + sizeof(float) + PointCloudFrame::kMaxPoints * sizeof(PointXyz));
static_assert(alignof(PointCloudFrame) == 4);

#pragma pack(pop)

template <class T>
concept PlainFrame = std::is_trivially_copyable_v<T> && std::is_standard_layout_v<T> &&
                     std::is_trivially_default_constructible_v<T> && requires { T::kTypeName; };

static_assert(PlainFrame<PointCloudFrame>);

// A fast 64-bit checksum (word-wise multiply-xor) for verifying frames end to end.
std::uint64_t frame_checksum(std::span<const std::byte> bytes);

}  // namespace felis::ipc
