// Walking references (Th. 5.2.1): what the CPG does at a given speed stimulus, measured on the
// plant, and their inverse: the S_STIM that realises a commanded sagittal speed. This is the
// "plain interpolation of the reference table", the peer of the behaviour coordination network
// (Th. 5.2.2-5.2.4).
//
//   const WalkingReferences refs = default_walking_references();
//   const double s_stim = stimulus_for_speed(refs, 0.08);   // m/s -> S_STIM
#pragma once

#include <string>
#include <vector>

namespace felis::behavior {

// One reference: the gait at S_STIM `speed_stimulus` walked straight on flat ground.
struct WalkingReference {
  double speed_stimulus = 0;  // S_STIM (Eq. 3.15-3.17)
  double sagittal_speed = 0;  // m/s, mean forward speed of the base
  double max_turning_rate = 0;  // rad/s reached the commanded way; 0: not measured, or turns the other way
};

// Sorted by speed_stimulus, strictly increasing in both S_STIM and speed (validated).
using WalkingReferences = std::vector<WalkingReference>;

// The references of the default locomotion parameters with the stack's steering
// (services/micro/locomotion/config/steering.yaml), measured by `felis bench behaviour`.
WalkingReferences default_walking_references();

// Throws std::invalid_argument naming the offending row: empty, unsorted, not increasing, not finite.
void validate(const WalkingReferences& refs);

// The S_STIM of a sagittal speed, linear between references; below the slowest reference it
// scales S_STIM down in proportion, above the fastest it holds the fastest. speed <= 0: 0.
double stimulus_for_speed(const WalkingReferences& refs, double sagittal_speed);
// The sagittal speed at an S_STIM, linear between references.
double speed_at_stimulus(const WalkingReferences& refs, double speed_stimulus);

}  // namespace felis::behavior
