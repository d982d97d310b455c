#include "felis/gait/gait_analysis.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace felis::gait {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

double wrap_angle(double a) { return std::remainder(a, kTwoPi); }

// Base pose at time t (linear interpolation between samples).
GaitSample sample_at(const GaitRecording& rec, double t) {
  const auto it = std::lower_bound(rec.begin(), rec.end(), t,
                                   [](const GaitSample& s, double v) { return s.t < v; });
  if (it == rec.begin()) return rec.front();
  if (it == rec.end()) return rec.back();
  const GaitSample& b = *it;
  const GaitSample& a = *(it - 1);
  const double u = b.t > a.t ? (t - a.t) / (b.t - a.t) : 0.0;
  GaitSample s = a;
  s.t = t;
  s.x = a.x + u * (b.x - a.x);
  s.y = a.y + u * (b.y - a.y);
  s.yaw = a.yaw + u * wrap_angle(b.yaw - a.yaw);
  return s;
}

double stance_overlap(const std::vector<ContactInterval>& contacts, double t0, double t1) {
  double total = 0;
  for (const auto& c : contacts) {
    total += std::max(0.0, std::min(c.liftoff, t1) - std::max(c.touchdown, t0));
  }
  return total;
}

// First footfall in [t0, t1), or -1.
double first_in(const std::vector<double>& footfalls, double t0, double t1) {
  const auto it = std::lower_bound(footfalls.begin(), footfalls.end(), t0);
  return it != footfalls.end() && *it < t1 ? *it : -1.0;
}

}  // namespace

const char* to_string(GaitLabel label) {
  switch (label) {
    case GaitLabel::kNone: return "none";
    case GaitLabel::kWalk: return "walk";
    case GaitLabel::kAmble: return "amble";
    case GaitLabel::kPace: return "pace";
    case GaitLabel::kSymmetricalWalk: return "symmetrical_walk";
    case GaitLabel::kTrot: return "trot";
    case GaitLabel::kAsymmetric: return "asymmetric";
  }
  return "none";
}

std::array<std::vector<ContactInterval>, kLegs> detect_contacts(const GaitRecording& rec,
                                                                const GaitAnalysisParams& p) {
  std::array<std::vector<ContactInterval>, kLegs> out;
  if (rec.empty()) return out;
  const double t_end = rec.back().t;
  for (std::size_t leg = 0; leg < kLegs; ++leg) {
    // Raw hysteresis intervals.
    std::vector<ContactInterval> raw;
    bool in = rec.front().force[leg] > p.on_force;
    if (in) raw.push_back({rec.front().t, t_end, false, false});
    for (std::size_t k = 1; k < rec.size(); ++k) {
      const double f = rec[k].force[leg];
      if (!in && f > p.on_force) {
        in = true;
        raw.push_back({rec[k].t, t_end, false, true});
      } else if (in && f < p.off_force) {
        in = false;
        raw.back().liftoff = rec[k].t;
        raw.back().closed = true;
      }
    }
    // Debounce: lifts shorter than min_swing join their neighbours, then short contacts go.
    std::vector<ContactInterval> merged;
    for (const auto& c : raw) {
      if (!merged.empty() && c.touchdown - merged.back().liftoff < p.min_swing) {
        merged.back().liftoff = c.liftoff;
        merged.back().closed = c.closed;
      } else {
        merged.push_back(c);
      }
    }
    for (const auto& c : merged) {
      if (c.liftoff - c.touchdown >= p.min_stance || !c.closed) out[leg].push_back(c);
    }
  }
  return out;
}

double circular_mean(const std::vector<double>& phases) {
  double s = 0, c = 0;
  int n = 0;
  for (double ph : phases) {
    if (ph < 0) continue;
    s += std::sin(kTwoPi * ph);
    c += std::cos(kTwoPi * ph);
    ++n;
  }
  if (n == 0) return -1.0;
  double m = std::atan2(s, c) / kTwoPi;
  if (m < 0) m += 1.0;
  return m >= 1.0 ? 0.0 : m;
}

GaitLabel classify(double phase, double duty, double lr, const GaitThresholds& th) {
  if (phase < 0) return GaitLabel::kNone;
  if (lr >= 0 && std::abs(lr - 0.5) > th.symmetry_band) return GaitLabel::kAsymmetric;
  if (std::min(phase, 1.0 - phase) <= th.pace_band) return GaitLabel::kPace;
  if (std::abs(phase - 0.5) <= th.trot_band) return GaitLabel::kTrot;
  if (phase < 0.5) return duty >= th.walk_duty ? GaitLabel::kWalk : GaitLabel::kAmble;
  return GaitLabel::kSymmetricalWalk;
}

GaitAnalysis analyze_gait(const GaitRecording& rec, const GaitAnalysisParams& p) {
  GaitAnalysis a;
  a.duty_factor.fill(-1.0);
  if (rec.size() < 2) return a;
  a.contacts = detect_contacts(rec, p);
  for (std::size_t leg = 0; leg < kLegs; ++leg) {
    for (const auto& c : a.contacts[leg]) {
      if (c.observed) a.footfalls[leg].push_back(c.touchdown);
    }
  }
  const auto& lh = a.footfalls[kLh];
  for (std::size_t k = 0; k + 1 < lh.size(); ++k) {
    Stride s;
    s.t0 = lh[k];
    s.t1 = lh[k + 1];
    const double period = s.t1 - s.t0;
    double duty_sum = 0;
    for (std::size_t leg = 0; leg < kLegs; ++leg) {
      s.duty[leg] = stance_overlap(a.contacts[leg], s.t0, s.t1) / period;
      duty_sum += s.duty[leg];
    }
    s.duty_mean = duty_sum / kLegs;
    std::vector<double> phases;
    const double lf = first_in(a.footfalls[kLf], s.t0, s.t1);
    if (lf >= 0) phases.push_back((lf - s.t0) / period);
    const double rh = first_in(a.footfalls[kRh], s.t0, s.t1);
    if (rh >= 0) {
      s.left_right_phase = (rh - s.t0) / period;
      const auto& rhs = a.footfalls[kRh];
      const auto next = std::upper_bound(rhs.begin(), rhs.end(), rh);
      const double rh_period = next != rhs.end() ? *next - rh : period;
      const double rf = first_in(a.footfalls[kRf], rh, rh + rh_period);
      if (rf >= 0) phases.push_back((rf - rh) / rh_period);
    }
    s.lateral_phase = circular_mean(phases);
    const GaitSample b0 = sample_at(rec, s.t0);
    const GaitSample b1 = sample_at(rec, s.t1);
    s.length = std::hypot(b1.x - b0.x, b1.y - b0.y);
    s.speed = s.length / period;
    s.heading_change = wrap_angle(b1.yaw - b0.yaw);
    s.label = classify(s.lateral_phase, s.duty_mean, s.left_right_phase, p.thresholds);
    a.strides.push_back(s);
  }
  std::vector<double> phases;
  const auto close_segment = [&] {
    GaitSegment& g = a.segments.back();
    g.duty_mean /= static_cast<double>(g.strides);
    g.speed /= static_cast<double>(g.strides);
    g.lateral_phase = circular_mean(phases);
    phases.clear();
  };
  for (const auto& s : a.strides) {
    if (!a.segments.empty() && a.segments.back().label == s.label) {
      a.segments.back().t1 = s.t1;
      ++a.segments.back().strides;
    } else {
      if (!a.segments.empty()) close_segment();
      a.segments.push_back({s.t0, s.t1, s.label, 1, 0.0, -1.0, 0.0});
    }
    a.segments.back().duty_mean += s.duty_mean;
    a.segments.back().speed += s.speed;
    phases.push_back(s.lateral_phase);
  }
  if (!a.segments.empty()) close_segment();
  if (!a.strides.empty()) {
    const double t0 = a.strides.front().t0;
    const double t1 = a.strides.back().t1;
    for (std::size_t leg = 0; leg < kLegs; ++leg) {
      a.duty_factor[leg] = stance_overlap(a.contacts[leg], t0, t1) / (t1 - t0);
    }
  }
  const GaitSample& first = rec.front();
  const GaitSample& last = rec.back();
  const double duration = last.t - first.t;
  a.distance = std::hypot(last.x - first.x, last.y - first.y);
  a.speed = duration > 0 ? a.distance / duration : 0.0;
  double yaw_total = 0;
  double max_dev = 0;
  const double c = std::cos(first.yaw), sn = std::sin(first.yaw);
  for (std::size_t k = 1; k < rec.size(); ++k) {
    yaw_total += wrap_angle(rec[k].yaw - rec[k - 1].yaw);
    const double dev = -(rec[k].x - first.x) * sn + (rec[k].y - first.y) * c;
    max_dev = std::max(max_dev, std::abs(dev));
  }
  a.heading_drift = duration > 0 ? yaw_total / duration : 0.0;
  a.lateral_deviation = max_dev;
  return a;
}

GaitSummary summarize(const GaitAnalysis& a, double t0, double t1) {
  GaitSummary g;
  g.t0 = t0;
  g.t1 = t1;
  g.duty.fill(0.0);
  std::vector<double> phases;
  std::array<std::size_t, static_cast<std::size_t>(GaitLabel::kAsymmetric) + 1> votes{};
  for (const auto& s : a.strides) {
    if (s.t0 < t0 || s.t1 > t1) continue;
    ++g.strides;
    for (std::size_t leg = 0; leg < kLegs; ++leg) g.duty[leg] += s.duty[leg];
    phases.push_back(s.lateral_phase);
    ++votes[static_cast<std::size_t>(s.label)];
    g.speed += s.speed;
  }
  if (g.strides == 0) {
    g.duty.fill(-1.0);
    return g;
  }
  const auto n = static_cast<double>(g.strides);
  for (double& d : g.duty) d /= n;
  g.speed /= n;
  g.lateral_phase = circular_mean(phases);
  g.label = static_cast<GaitLabel>(std::max_element(votes.begin(), votes.end()) - votes.begin());
  return g;
}

bool gait_changed(const GaitSummary& before, const GaitSummary& after,
                  const GaitChangeThresholds& th) {
  if (before.strides == 0 || after.strides == 0) return false;
  if (before.label != after.label) return true;
  if (before.lateral_phase >= 0 && after.lateral_phase >= 0) {
    const double d = std::abs(after.lateral_phase - before.lateral_phase);
    if (std::min(d, 1.0 - d) >= th.phase_change) return true;
  }
  for (std::size_t leg = 0; leg < kLegs; ++leg) {
    if (std::abs(after.duty[leg] - before.duty[leg]) >= th.duty_change) return true;
  }
  return false;
}

std::string to_json(const GaitAnalysis& a) {
  std::string out = "{";
  char buf[320];
  std::vector<double> phases;
  double duty = 0;
  for (const auto& s : a.strides) {
    phases.push_back(s.lateral_phase);
    duty += s.duty_mean;
  }
  if (!a.strides.empty()) duty /= static_cast<double>(a.strides.size());
  std::snprintf(buf, sizeof buf,
                "\"distance\":%.4f,\"speed\":%.4f,\"heading_drift\":%.5f,"
                "\"lateral_deviation\":%.4f,\"strides\":%zu,\"lateral_phase\":%.3f,"
                "\"duty_mean\":%.3f,\"duty_factor\":[%.3f,%.3f,%.3f,%.3f]",
                a.distance, a.speed, a.heading_drift, a.lateral_deviation, a.strides.size(),
                circular_mean(phases), duty,
                a.duty_factor[0], a.duty_factor[1], a.duty_factor[2], a.duty_factor[3]);
  out += buf;
  out += ",\"segments\":[";
  for (std::size_t k = 0; k < a.segments.size(); ++k) {
    const auto& s = a.segments[k];
    std::snprintf(buf, sizeof buf,
                  "%s{\"t0\":%.3f,\"t1\":%.3f,\"label\":\"%s\",\"strides\":%zu,\"duty_mean\":%.3f,"
                  "\"lateral_phase\":%.3f,\"speed\":%.4f}",
                  k ? "," : "", s.t0, s.t1, to_string(s.label), s.strides, s.duty_mean,
                  s.lateral_phase, s.speed);
    out += buf;
  }
  out += "]}";
  return out;
}

std::string to_json(const GaitSummary& g) {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "{\"t0\":%.3f,\"t1\":%.3f,\"strides\":%zu,\"label\":\"%s\",\"lateral_phase\":%.3f,"
                "\"duty_factor\":[%.3f,%.3f,%.3f,%.3f],\"speed\":%.4f}",
                g.t0, g.t1, g.strides, to_string(g.label), g.lateral_phase, g.duty[0], g.duty[1],
                g.duty[2], g.duty[3], g.speed);
  return buf;
}

}  // namespace felis::gait
