// Gait analysis (felis_gait_analysis): footfalls from per-foot contact-force time series, duty
// factor, Hildebrand's lateral-sequence phase, gait labels, stride length, speed, heading drift
// and labelled segments. Shared by the locomotion tests, the benchmarks and the dashboard tooling.
// No IPC, no dependence on the controller; legs in robot order lf, rf, lh, rh.
//
//   GaitRecording rec;                      // samples at any fixed or variable rate
//   rec.push_back({t, {f_lf, f_rf, f_lh, f_rh}, x, y, yaw});
//   GaitAnalysis a = analyze_gait(rec);     // GaitAnalysisParams{} for thresholds
//   for (const auto& s : a.segments) s.label ...
//
// Definitions (Hildebrand 1965 "Symmetrical gaits of horses", Science 150:701-708; 1976 "Analysis
// of tetrapod gaits", in Neural Control of Locomotion, 203-236):
//   footfall       touchdown: force rises above `on_force` after having been below `off_force`
//                  for at least `min_swing` (hysteresis, debounced both ways)
//   stride         from one footfall of the reference hind foot (lh) to its next
//   duty factor    stance time of a foot / its stride time
//   lateral phase  (time from a hind footfall to the next footfall of the ipsilateral fore foot)
//                  / hind stride, in [0, 1); mean of both sides (circular)
// Labels (thresholds in GaitThresholds, README "Gait labels"):
//   pace             lateral phase within pace_band of 0 (or 1): lateral pairs together
//   trot             lateral phase within trot_band of 0.5: diagonal pairs together
//   walk / amble     lateral-sequence phase (pace_band .. 0.5 - trot_band): walk if the mean duty
//                    factor >= walk_duty, amble (Hildebrand's running walk) if below
//   symmetrical walk diagonal-sequence phase (0.5 + trot_band .. 1 - pace_band): the thesis's
//                    "symmetrical walk" between pace and trot (Th. 3.2.3.1, README)
//   asymmetric       hind left-right phase farther than symmetry_band from 0.5 (bound, gallop)
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace felis::gait {

inline constexpr std::size_t kLegs = 4;
enum Leg : std::size_t { kLf = 0, kRf = 1, kLh = 2, kRh = 3 };

struct GaitSample {
  double t = 0;                       // s
  std::array<double, kLegs> force{};  // N, normal ground force per foot
  double x = 0, y = 0;                // m, base position in the world (odom) frame
  double yaw = 0;                     // rad, base heading
};
using GaitRecording = std::vector<GaitSample>;

enum class GaitLabel { kNone, kWalk, kAmble, kPace, kSymmetricalWalk, kTrot, kAsymmetric };
const char* to_string(GaitLabel label);

struct GaitThresholds {
  double pace_band = 0.1;      // |phase| <= band (mod 1): pace
  double trot_band = 0.1;      // |phase - 0.5| <= band: trot
  double walk_duty = 0.5;      // Hildebrand: walking gaits have duty factor >= 0.5
  double symmetry_band = 0.15; // |hind left-right phase - 0.5| > band: asymmetric
};

struct GaitAnalysisParams {
  double on_force = 5.0;     // N: touchdown above
  double off_force = 2.0;    // N: lift-off below (hysteresis: off < on)
  double min_stance = 0.03;  // s: shorter contacts are ignored
  double min_swing = 0.03;   // s: shorter lifts are ignored
  GaitThresholds thresholds;
};

struct ContactInterval {
  double touchdown = 0;  // s
  double liftoff = 0;    // s; the end of the recording if still in contact
  bool closed = true;    // false: still in contact at the end
  bool observed = true;  // false: already in contact at the first sample (not a footfall)
};

// Stance intervals per foot with hysteresis and debouncing. Samples must be in time order.
std::array<std::vector<ContactInterval>, kLegs> detect_contacts(const GaitRecording& recording,
                                                                const GaitAnalysisParams& params);

struct Stride {
  double t0 = 0, t1 = 0;          // s, consecutive lh footfalls
  std::array<double, kLegs> duty{};  // duty factor per foot over this stride (-1: no data)
  double duty_mean = 0;
  double lateral_phase = -1;      // [0, 1), -1 if a fore footfall is missing
  double left_right_phase = -1;   // rh footfall after lh / stride, [0, 1)
  double length = 0;              // m, base displacement over the stride
  double speed = 0;               // m/s
  double heading_change = 0;      // rad, yaw(t1) - yaw(t0), wrapped
  GaitLabel label = GaitLabel::kNone;
};

struct GaitSegment {
  double t0 = 0, t1 = 0;
  GaitLabel label = GaitLabel::kNone;
  std::size_t strides = 0;
  double duty_mean = 0;       // mean over its strides
  double lateral_phase = -1;  // circular mean over its strides
  double speed = 0;           // m/s, mean over its strides
};

struct GaitAnalysis {
  std::array<std::vector<ContactInterval>, kLegs> contacts;
  std::array<std::vector<double>, kLegs> footfalls;  // s, touchdown times per foot
  std::array<double, kLegs> duty_factor{};           // per foot over complete strides, -1: none
  std::vector<Stride> strides;
  std::vector<GaitSegment> segments;  // consecutive strides with the same label merged
  double distance = 0;        // m, straight-line base displacement over the recording
  double speed = 0;           // m/s, distance / duration
  double heading_drift = 0;   // rad/s: (yaw_end - yaw_start, unwrapped) / duration
  double lateral_deviation = 0;  // m, largest distance from the initial heading line
};

// Circular mean of phases in [0, 1) (-1 entries ignored); -1 if none.
double circular_mean(const std::vector<double>& phases);
// The label for a lateral phase, mean duty factor and hind left-right phase.
GaitLabel classify(double lateral_phase, double duty_mean, double left_right_phase,
                   const GaitThresholds& thresholds = {});

GaitAnalysis analyze_gait(const GaitRecording& recording, const GaitAnalysisParams& params = {});

// The gait over a time window: the strides that lie within [t0, t1].
struct GaitSummary {
  double t0 = 0, t1 = 0;
  std::size_t strides = 0;
  std::array<double, kLegs> duty{};  // mean duty factor per foot over the strides (-1: none)
  double lateral_phase = -1;         // circular mean of the strides' lateral phases
  GaitLabel label = GaitLabel::kNone;  // the label of the most strides (kNone: no strides)
  double speed = 0;                  // m/s, mean stride speed
};
GaitSummary summarize(const GaitAnalysis& analysis, double t0, double t1);

// Whether the gait after differs from the gait before (e.g. around a leg injury): another
// majority label, a lateral phase moved by at least `phase_change` (circular), or some foot's duty
// factor moved by at least `duty_change`. False when either window has no strides.
struct GaitChangeThresholds {
  double phase_change = 0.05;
  double duty_change = 0.05;
};
bool gait_changed(const GaitSummary& before, const GaitSummary& after,
                  const GaitChangeThresholds& thresholds = {});

// One JSON object (no trailing newline) with the summary and the segments, for benches/tools.
std::string to_json(const GaitAnalysis& analysis);
std::string to_json(const GaitSummary& summary);

}  // namespace felis::gait
