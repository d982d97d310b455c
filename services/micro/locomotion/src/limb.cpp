#include "felis/locomotion/limb.h"

#include <stdexcept>
#include <string>

namespace felis::locomotion {
namespace {

MuscleSpec spec(double f_max, double r_hip, double r_knee, double l_opt = 0.08) {
  MuscleSpec s;
  s.muscle.f_max = f_max;
  s.muscle.l_opt = l_opt;
  s.r_hip = r_hip;
  s.r_knee = r_knee;
  return s;
}

}  // namespace

LimbParams default_limb_params() {
  // F_max r of the extensors ~ 6 N m, of the flexors ~ 3.6 N m: below the MX-106 stall torque
  // (8.4 N m) with room for the servo's own loop; 3 cm moment arms (a cat's hip and knee arms are
  // 1-2 cm at a quarter of the robot's mass, Th. App. A scale).
  // l_opt (hind 70 mm, fore 53 mm) and BFP's knee arm (0.2 mm: practically a hip extensor) are
  // from `felis optimize stability` (README); the first version had l_opt 80 mm and 25 mm.
  LimbParams p;
  constexpr double kHindOpt = 0.0702041, kForeOpt = 0.052855;
  p.hind[kIp] = spec(120, -0.03, 0, kHindOpt);
  p.hind[kBfa] = spec(200, 0.03, 0, kHindOpt);
  p.hind[kBfp] = spec(150, 0.02, 0.000220833, kHindOpt);
  p.hind[kVa] = spec(200, 0, -0.03, kHindOpt);
  // The cat's shoulder joint opens backward: its flexors (SF) retract the humerus, the
  // stance-active muscle of App. B.2.1; the extensors (SE) protract it in late swing (E1).
  p.fore[kSf] = spec(200, 0.03, 0, kForeOpt);
  p.fore[kSe] = spec(120, -0.03, 0, kForeOpt);
  p.fore[kEe] = spec(200, 0, -0.03, kForeOpt);
  p.fore[kEf] = spec(120, 0, 0.03, kForeOpt);
  p.fore[kWe] = spec(60, 0, 0);
  p.fore[kWf] = spec(60, 0, 0);
  return p;
}

void validate(const LimbParams& p) {
  for (std::size_t m = 0; m < kHindMuscles; ++m) {
    validate(p.hind[m].muscle, (std::string("hind.") + kHindMuscleNames[m]).c_str());
  }
  for (std::size_t m = 0; m < kForeMuscles; ++m) {
    validate(p.fore[m].muscle, (std::string("fore.") + kForeMuscleNames[m]).c_str());
  }
  if (p.muscle_substeps < 1) {
    throw std::invalid_argument("limb: muscle_substeps: " + std::to_string(p.muscle_substeps) +
                                " (expected >= 1)");
  }
}

const MuscleSpec& muscle_spec(const LimbParams& p, bool fore, std::size_t m) {
  return fore ? p.fore.at(m) : p.hind.at(m);
}

const char* muscle_name(bool fore, std::size_t m) {
  return fore ? kForeMuscleNames.at(m) : kHindMuscleNames.at(m);
}

double muscle_tendon_length(const MuscleSpec& s, double dq_hip, double dq_knee) {
  return s.muscle.l_opt + s.muscle.l_slack - s.r_hip * dq_hip - s.r_knee * dq_knee;
}

}  // namespace felis::locomotion
