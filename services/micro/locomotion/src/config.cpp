#include "felis/locomotion/config.h"

#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace felis::locomotion {
namespace {

using node::Range;

// One list of every scalar and list parameter with its place in LocomotionParams: the schema is
// built from a default-constructed instance, the loader writes into the result.
template <class Visitor>
void visit(LocomotionParams& p, Visitor&& v) {
  RhythmParams& r = p.rhythm;
  v.scalar("rhythm.tau", r.tau, Range::positive(), "", "τ, time constant of x_i (Eq. 3.15)");
  v.scalar("rhythm.T", r.T, Range::positive(), "", "T, time constant of v_i (Eq. 3.16)");
  v.scalar("rhythm.b", r.b, Range::any(), "", "b, adaptation rate (Eq. 3.15)");
  v.scalar("rhythm.tau_f", r.tau_f, Range::positive(), "1/s", "τ_f, S_STIM to neuron-time rate");
  v.flag("rhythm.literal_v_term", r.literal_v_term, "keep the printed +v_i of Eq. 3.15");
  v.list("rhythm.alpha0", std::span<double>(r.alpha0), Range::any(), "", "α_i,0 (Eq. 3.17)");
  v.matrix("rhythm.w_rg", r.w_rg, "w_RG,ij inhibition of i by j (Table 3.2)");
  v.matrix("rhythm.w_fr", r.w_fr, "w_FR,ij force afferent of leg j to RG i");
  v.matrix("rhythm.w_sr", r.w_sr, "w_SR,ij swing afferent of leg j to RG i");
  v.matrix("rhythm.w_ns", r.w_ns, "w_NS,ij nociceptor of leg j (Sec. 3.2.2.2)");
  v.choice("rhythm.nociceptor_form", r.nociceptor_form);
  v.scalar("rhythm.mu_hl", r.mu_hl, Range::any(), "", "μ_HL of G_STIM (Eq. 3.17)");
  v.scalar("rhythm.lambda_hl", r.lambda_hl, Range::any(), "", "λ_HL of G_STIM");
  v.scalar("rhythm.eta_hl", r.eta_hl, Range::any(), "", "η_HL of G_STIM");
  v.scalar("rhythm.mu_fl", r.mu_fl, Range::positive(), "", "μ_FL of G_STIM");
  v.scalar("rhythm.lambda_fl", r.lambda_fl, Range::any(), "", "λ_FL of G_STIM");
  v.scalar("rhythm.eta_fl", r.eta_fl, Range::any(), "", "η_FL of G_STIM");
  v.scalar("rhythm.nociceptor_lambda_hl", r.nociceptor_lambda_hl, Range::any(), "", "λ_HL of the nociceptor term's G_STIM");
  v.scalar("rhythm.nociceptor_eta_hl", r.nociceptor_eta_hl, Range::any(), "", "η_HL of the nociceptor term's G_STIM");
  v.scalar("rhythm.nociceptor_lambda_fl", r.nociceptor_lambda_fl, Range::any(), "", "λ_FL of the nociceptor term's G_STIM");
  v.scalar("rhythm.nociceptor_eta_fl", r.nociceptor_eta_fl, Range::any(), "", "η_FL of the nociceptor term's G_STIM");
  v.scalar("rhythm.theta", r.theta, Range::any(), "", "Θ, firing threshold (Eq. 3.18)");
  v.scalar("rhythm.gamma_ref", r.gamma_ref, {0, 1, true, true}, "", "γ^ref (Eq. 3.19)");
  v.scalar("rhythm.R", r.R, Range::positive(), "", "R, refractory drop (Eq. 3.19)");
  v.scalar("rhythm.dt", r.dt, Range::positive(), "s", "control tick");
  v.scalar("rhythm.max_substep", r.max_substep, Range::positive(), "", "largest neuron-time step");
  PatternParams& f = p.pattern;
  v.list("pattern.phi_fore", std::span<double>(f.phi_fore), {-1e9, 30, false, true}, "", "φ_k^(F)");
  v.list("pattern.psi_fore", std::span<double>(f.psi_fore), Range::positive(), "", "ψ_k^(F)");
  v.list("pattern.phi_hind", std::span<double>(f.phi_hind), {-1e9, 30, false, true}, "", "φ_k^(H)");
  v.list("pattern.psi_hind", std::span<double>(f.psi_hind), Range::positive(), "", "ψ_k^(H)");
  v.scalar("pattern.spikes_per_unit", f.spikes_per_unit, Range::positive(), "", "RG spikes per pf unit");
  HindReflexParams& h = p.reflex.hind;
  v.list("reflex.hind.s0", std::span<double>(h.s0), Range::any(), "", "S_0 of IP BFA BFP VA");
  const auto gain = [&v](const char* key, double& x, const char* unit, const char* doc) {
    v.scalar(key, x, Range::any(), unit, doc);
  };
  gain("reflex.hind.g_bfa_f", h.g_bfa_f, "", "G_BFA^F (B.1)");
  gain("reflex.hind.g_bfa_l", h.g_bfa_l, "1/m", "G_BFA^l (B.1)");
  gain("reflex.hind.g_ip_f", h.g_ip_f, "", "G_IP^f (B.2)");
  gain("reflex.hind.g_ip_l", h.g_ip_l, "1/m", "G_IP^l (B.2)");
  gain("reflex.hind.l_off_bfa", h.l_off_bfa, "m", "l_off,BFA (B.1, B.2, B.5)");
  gain("reflex.hind.c_bfp_st", h.c_bfp_st, "", "C_BFP^st (B.3)");
  gain("reflex.hind.g_bfp_f_st", h.g_bfp_f_st, "", "G_BFP^F (B.3)");
  gain("reflex.hind.g_va_f", h.g_va_f, "", "G_VA^F (B.4)");
  gain("reflex.hind.g_va_fplus", h.g_va_fplus, "", "G_VA^{F+}: VA's own force feedback (B.4, text)");
  gain("reflex.hind.g_bfa_y", h.g_bfa_y, "", "G_BFA^y (B.5)");
  gain("reflex.hind.g_bfa_ls", h.g_bfa_ls, "1/m", "G_BFA^{l,S} (B.5)");
  gain("reflex.hind.g_ip_y", h.g_ip_y, "", "G_IP^y (B.6)");
  gain("reflex.hind.g_ip_ls", h.g_ip_ls, "1/m", "G_IP^{l,S} (B.6)");
  gain("reflex.hind.l_off_ip", h.l_off_ip, "m", "l_off,IP (B.6)");
  gain("reflex.hind.g_va_y", h.g_va_y, "", "G_VA^Y (B.7)");
  gain("reflex.hind.c_va", h.c_va, "", "C_VA (B.7)");
  gain("reflex.hind.g_bfp_y", h.g_bfp_y, "", "G_BFP^Y (B.8)");
  gain("reflex.hind.c_bfp", h.c_bfp, "", "C_BFP (B.8)");
  gain("reflex.hind.g_bfp_f_sw", h.g_bfp_f_sw, "", "G_BFP^F (B.8)");
  ForeReflexParams& g = p.reflex.fore;
  v.list("reflex.fore.s0", std::span<double>(g.s0), Range::any(), "", "S_0 of SF SE EE EF WE WF");
  gain("reflex.fore.g_sf_f", g.g_sf_f, "", "G_SF^F (B.9, B.11)");
  gain("reflex.fore.g_sf_l", g.g_sf_l, "1/m", "G_SF^l (B.9)");
  gain("reflex.fore.l_off_sf", g.l_off_sf, "m", "l_off,SF (B.9, B.10, B.15, B.16)");
  gain("reflex.fore.g_sf_fa", g.g_sf_fa, "", "G_SF^{F,A} (B.9)");
  gain("reflex.fore.g_se_f", g.g_se_f, "", "G_SE^F (B.10)");
  gain("reflex.fore.g_se_l", g.g_se_l, "1/m", "G_SE^l (B.10, B.16)");
  gain("reflex.fore.c_ee", g.c_ee, "", "C_EE (B.11)");
  gain("reflex.fore.g_wf_f", g.g_wf_f, "", "G_WF^F (B.13)");
  gain("reflex.fore.c_wf", g.c_wf, "", "C_WF (B.14)");
  gain("reflex.fore.g_sf_y", g.g_sf_y, "", "G_SF^Y (B.15)");
  gain("reflex.fore.g_sf_ls", g.g_sf_ls, "1/m", "G_SF^l in swing (B.15)");
  gain("reflex.fore.g_se_y", g.g_se_y, "", "G_SE^Y (B.16)");
  gain("reflex.fore.g_ee_y", g.g_ee_y, "", "G_EE^Y (B.17)");
  gain("reflex.fore.g_ee_l", g.g_ee_l, "1/m", "G_EE^l (B.17)");
  gain("reflex.fore.g_ef_y", g.g_ef_y, "", "G_EF^Y (B.18)");
  gain("reflex.fore.g_ef_l", g.g_ef_l, "1/m", "G_EF^l (B.18)");
  gain("reflex.fore.l_off_ef", g.l_off_ef, "m", "l_off,EF (B.17, B.18)");
  gain("reflex.fore.g_we_y", g.g_we_y, "", "G_WE^Y (B.19)");
  gain("reflex.fore.g_wf_y", g.g_wf_y, "", "G_WF^Y (B.20)");
  v.scalar("reflex.length_scale", p.reflex.length_scale, Range::positive(), "",
           "thesis length units per metre of fibre stretch");
  const auto muscle = [&v](const std::string& prefix, MuscleSpec& m) {
    v.scalar(prefix + ".f_max", m.muscle.f_max, Range::positive(), "N", "maximum isometric force");
    v.scalar(prefix + ".l_opt", m.muscle.l_opt, Range::positive(), "m", "optimal fibre length");
    v.scalar(prefix + ".l_slack", m.muscle.l_slack, Range::positive(), "m", "tendon slack length");
    v.scalar(prefix + ".v_max", m.muscle.v_max, Range::positive(), "l_opt/s", "max shortening speed");
    v.scalar(prefix + ".r_hip", m.r_hip, Range::closed(-0.2, 0.2), "m", "moment arm on hip_y");
    v.scalar(prefix + ".r_knee", m.r_knee, Range::closed(-0.2, 0.2), "m", "moment arm on knee");
  };
  for (std::size_t k = 0; k < kHindMuscles; ++k) {
    muscle(std::string("muscles.hind.") + kHindMuscleNames[k], p.limb.hind[k]);
  }
  for (std::size_t k = 0; k < kForeMuscles; ++k) {
    muscle(std::string("muscles.fore.") + kForeMuscleNames[k], p.limb.fore[k]);
  }
  v.integer("muscles.substeps", p.limb.muscle_substeps, Range::closed(1, 100),
            "backward-Euler steps per tick");
  v.choice("servo_reference", p.servo_reference);
  v.text("posture", p.posture, "reference posture of the robot description");
  v.scalar("touchdown_force", p.touchdown_force, Range::at_least(0), "N", "swing ends above it");
  v.scalar("min_swing_time", p.min_swing_time, Range::positive(), "s", "earliest touchdown");
  v.scalar("swing_release", p.swing_release, Range::closed(0, 0.99), "",
           "touchdown ends the swing after the PF burst fell below this (0: off)");
  v.scalar("max_swing_time", p.max_swing_time, Range::positive(), "s", "swing time-out");
  v.scalar("turn_gain", p.turn_gain, Range::closed(-1, 1), "rad", "hip_z per unit direction");
  v.scalar("coronal_gain", p.coronal_gain, Range::closed(-0.5, 0.5), "rad",
           "hip_x per unit lateral: swing steps that way, stance pushes back (right legs mirrored)");
  v.flag("turn_antisymmetric", p.turn_antisymmetric, "right legs' hip_z turn takes the opposite angle");
  v.scalar("turn_kp", p.turn_kp, Range::at_least(0), "s/rad", "turning-rate feedback, proportional");
  v.scalar("turn_ki", p.turn_ki, Range::at_least(0), "1/rad", "turning-rate feedback, integral (heading hold)");
  v.scalar("turn_gain_injured", p.turn_gain_injured, Range::closed(-1, 1), "rad",
           "turn_gain with a nociceptor at 1 (max N_j; linear between)");
  v.scalar("turn_kp_injured", p.turn_kp_injured, Range::at_least(0), "s/rad", "turn_kp with a nociceptor at 1");
  v.scalar("turn_ki_injured", p.turn_ki_injured, Range::at_least(0), "1/rad", "turn_ki with a nociceptor at 1");
  v.scalar("turn_integral_limit", p.turn_integral_limit, Range::at_least(0), "", "largest integral share of direction");
  v.scalar("body_weight", p.body_weight, Range::at_least(0), "N", "0: from the description");
  v.scalar("load_share", p.load_share, Range::closed(0.01, 1), "",
           "F_j = foot force / (load_share body_weight)");
  v.scalar("load_filter_time", p.load_filter_time, Range::closed(0, 1), "s",
           "low-pass time constant of the load afferents F_j (0: unfiltered)");
  v.scalar("reference_stiffness", p.reference_stiffness, Range::at_least(0), "N m/rad",
           "spring about the posture added to the muscle torque (measured mode)");
  v.scalar("goal_stiffness", p.goal_stiffness, Range::at_least(0), "N m/rad",
           "posture mode: q_goal = q_ref + tau / goal_stiffness; 0: the servo's stiffness");
  v.scalar("goal_damping", p.goal_damping, Range::at_least(0), "N m s/rad",
           "posture mode: viscous term, q_goal = q_ref + (tau - goal_damping qdot) / goal_stiffness");
  SpeedSchedule& sch = p.speed_schedule;
  v.scalar("speed_schedule.s_crawl", sch.s_crawl, Range::at_least(0), "",
           "S_STIM at and below which the crawl values hold, linear up to s_slow (0: no crawl knot)");
  v.scalar("speed_schedule.s_slow", sch.s_slow, Range::at_least(0), "",
           "S_STIM at which the slow values hold (and below it without a crawl knot)");
  v.scalar("speed_schedule.s_base", sch.s_base, Range::at_least(0), "",
           "S_STIM at which the base values hold (and above it without a fast knot), linear between (0: no schedule)");
  v.scalar("speed_schedule.s_fast", sch.s_fast, Range::at_least(0), "",
           "S_STIM at and above which the fast values hold, linear from s_base (0: no fast knot)");
  for (ScheduledValue& value : sch.values) {
    v.scalar("speed_schedule.slow." + value.key, value.slow, Range::any(), "",
             "value at S_STIM = s_slow (the base: the key itself)");
  }
  for (ScheduledValue& value : sch.values) {
    v.scalar("speed_schedule.crawl." + value.key, value.crawl, Range::any(), "",
             "value at S_STIM <= s_crawl");
  }
  for (ScheduledValue& value : sch.values) {
    v.scalar("speed_schedule.fast." + value.key, value.fast, Range::any(), "",
             "value at S_STIM >= s_fast");
  }
}

// Finds the scalar of one key; the schedule's own keys are not fields of the controller.
struct FieldFinder {
  std::string_view key;
  double* found = nullptr;
  void scalar(const std::string& k, double& x, Range, const char*, const char*) {
    if (k == key && !k.starts_with("speed_schedule.")) found = &x;
  }
  void integer(const std::string&, int&, Range, const char*) {}
  void flag(const std::string&, bool&, const char*) {}
  void text(const std::string&, std::string&, const char*) {}
  void list(const std::string&, std::span<double>, Range, const char*, const char*) {}
  void matrix(const std::string&, Matrix4&, const char*) {}
  void choice(const std::string&, NociceptorForm&) {}
  void choice(const std::string&, ServoReference&) {}
};

struct SchemaBuilder {
  node::ParamSchema& schema;
  void scalar(const std::string& key, double& x, Range range, const char* unit, const char* doc) {
    schema.add_double(key, x, range, unit, doc);
  }
  void integer(const std::string& key, int& x, Range range, const char* doc) {
    schema.add_int(key, x, range, "", doc);
  }
  void flag(const std::string& key, bool& x, const char* doc) { schema.add_bool(key, x, doc); }
  void text(const std::string& key, std::string& x, const char* doc) {
    schema.add_string(key, x, doc);
  }
  void list(const std::string& key, std::span<double> x, Range range, const char* unit,
            const char* doc) {
    schema.add_double_list(key, std::vector<double>(x.begin(), x.end()), range, x.size(), unit, doc);
  }
  void matrix(const std::string& key, Matrix4& m, const char* doc) {
    std::vector<double> flat;
    for (const auto& row : m) flat.insert(flat.end(), row.begin(), row.end());
    schema.add_double_list(key, flat, Range::any(), 16, "", std::string(doc) + ", row-major 4x4");
  }
  void choice(const std::string& key, NociceptorForm& f) {
    static const char* names[] = {"additive", "multiplicative", "literal"};
    schema.add_string(key, names[static_cast<int>(f)], "N_j in Eq. 3.17 (README)",
                      {"additive", "multiplicative", "literal"});
  }
  void choice(const std::string& key, ServoReference& r) {
    schema.add_string(key, r == ServoReference::kMeasured ? "measured" : "posture",
                      "torque-to-goal reference (Th. 3.3.6.3, README)", {"measured", "posture"});
  }
};

struct Reader {
  const node::Params& params;
  void scalar(const std::string& key, double& x, Range, const char*, const char*) {
    x = params.get_double(key);
  }
  void integer(const std::string& key, int& x, Range, const char*) {
    x = static_cast<int>(params.get_int(key));
  }
  void flag(const std::string& key, bool& x, const char*) { x = params.get_bool(key); }
  void text(const std::string& key, std::string& x, const char*) { x = params.get_string(key); }
  void list(const std::string& key, std::span<double> x, Range, const char*, const char*) {
    const auto& v = params.get_double_list(key);
    std::copy(v.begin(), v.end(), x.begin());
  }
  void matrix(const std::string& key, Matrix4& m, const char*) {
    const auto& v = params.get_double_list(key);
    for (std::size_t k = 0; k < 16; ++k) m[k / 4][k % 4] = v[k];
  }
  void choice(const std::string& key, NociceptorForm& f) {
    const std::string& s = params.get_string(key);
    f = s == "additive" ? NociceptorForm::kAdditive
        : s == "multiplicative" ? NociceptorForm::kMultiplicative
                                : NociceptorForm::kLiteral;
  }
  void choice(const std::string& key, ServoReference& r) {
    r = params.get_string(key) == "measured" ? ServoReference::kMeasured : ServoReference::kPosture;
  }
};

// "file.yaml:12" -> line 12 (0 if none).
int line_of(const node::Params& params, const std::string& key) {
  const std::string& src = params.source(key);
  const auto colon = src.rfind(':');
  if (colon == std::string::npos) return 0;
  try {
    return std::stoi(src.substr(colon + 1));
  } catch (const std::exception&) {
    return 0;
  }
}

}  // namespace

double* scalar_field(LocomotionParams& params, std::string_view key) {
  FieldFinder finder{key};
  visit(params, finder);
  return finder.found;
}

void declare_locomotion_params(node::ParamSchema& schema) {
  LocomotionParams defaults;
  SchemaBuilder b{schema};
  visit(defaults, b);
  schema.add_double_list("rhythm.r", std::vector<double>{}, Range::any(), std::nullopt, "",
                         "Table 3.2 r_1..r_23 (23 values); overrides w_rg, w_fr, w_sr if given");
}

node::ParamSchema locomotion_param_schema() {
  node::ParamSchema schema("locomotion");
  declare_locomotion_params(schema);
  return schema;
}

LocomotionParams locomotion_params_from(const node::Params& params) {
  LocomotionParams p;
  Reader r{params};
  visit(p, r);
  return p;
}

namespace {

LocomotionParams finish(const node::Params& params, const std::string& source) {
  LocomotionParams p = locomotion_params_from(params);
  const auto& v = params.get_double_list("rhythm.r");
  if (!v.empty() && v.size() != 23) {
    throw node::ConfigError(source, line_of(params, "rhythm.r"), "rhythm.r",
                            "rhythm.r: " + std::to_string(v.size()) +
                                " values (expected 23: r_1..r_23 of Th. Table 3.2)");
  }
  try {
    if (!v.empty()) {
      if (std::abs(v[0] - std::round(v[0])) > 1e-9 || v[0] < 1 || v[0] > 6) {
        throw node::ConfigError(source, line_of(params, "rhythm.r"), "rhythm.r",
                                "rhythm.r[0]: " + std::to_string(v[0]) +
                                    " (r_1 must be an integer in 1..6, Th. Table 3.2)");
      }
      std::array<double, 23> r{};
      std::copy(v.begin(), v.end(), r.begin());
      p.rhythm = rhythm_params_from_r(r, p.rhythm);
    }
    validate(p);
  } catch (const std::invalid_argument& e) {
    throw node::ConfigError(source, 0, "", e.what());
  }
  return p;
}

}  // namespace

LocomotionParams checked_locomotion_params(const node::Params& params, const std::string& source) {
  return finish(params, source);
}

LocomotionParams load_locomotion_params(const std::filesystem::path& yaml_file) {
  return finish(node::load_params(locomotion_param_schema(), yaml_file), yaml_file.string());
}

LocomotionParams locomotion_params_from_string(std::string_view yaml, std::string_view source) {
  return finish(node::load_params_from_string(locomotion_param_schema(), yaml, source),
                std::string(source));
}

}  // namespace felis::locomotion
