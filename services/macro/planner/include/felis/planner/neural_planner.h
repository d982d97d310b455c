// The neural path planner of Th. 4.2: one neuron per planning-graph vertex, connections within
// gamma_inf (Alg. 9, Eq. 4.10), forward transmission (FT, Alg. 8, Eq. 4.1-4.10) from the start
// until the target fires, then backward transmission from the target (BT, Eq. 4.16-4.20) with
// synaptic pruning (SP, Eq. 4.11-4.15) that drops the neurons a straight connection can replace.
//
// Readings (services/macro/README.md gives them in full):
//  - FT: a fired neuron i releases E_i(t) = (P_PSP / tau_ft) exp(-t_imp / tau_ft), the derivative
//    of its PSP (Eq. 4.5); the signal on connection i -> j grows by E_i / X_ext_ij per step
//    (Eq. 4.1, 4.6: the potential force is the released energy against the external influence),
//    where X_ext_ij is the cognitive map's cost per metre of the connection (Eq. 4.7: s_f + s_w +
//    s_s + s_unp on the mesh). j fires when the signal reaches ||r_i - r_j|| (Eq. 4.3); its travel
//    time T_ij (Eq. 4.4) is the number of steps that took. A neuron fires once per wave: the
//    inhibition A of Eq. 4.2 acts on neurons already fired (F_ij of Alg. 8: i fired, j not).
//    Because a connection's signal depends only on when its source fired, the network's firing
//    times are computed exactly by an event queue instead of stepping every connection each
//    step; forward_transmission_clocked() is the literal stepped network, and the tests check
//    that both give the same firing times. A signal's range is finite (the released energy sums
//    to P_PSP): a connection costing more than that never fires.
//  - BT: the target fires first; a neuron receives the PSP of the neuron it excited in FT (the FT
//    connection that fired it, weight bt_weight; 0 elsewhere) and fires when tanh of its input
//    reaches Theta, refractory by R afterwards, so the backward spike retraces the FT connections.
//  - SP: when the backward spike reaches k, the neuron i it passed last is pruned when its age
//    W_i (Eq. 4.11, initial W0) reaches 0 with mu = sgn(eta - eps), eps = h_i^PSP (alpha_l
//    beta_l + alpha_d beta_d) (Eq. 4.13-4.15), the lengths divided by gamma_inf (the map's
//    resolution), j the last neuron kept; the connection j -> k replaces j -> i -> k. Our addition:
//    a shortcut is taken only when the map's cost of the straight j -> k is finite and at most
//    (1 + pruning_tolerance) times the FT path it replaces, so pruning cannot walk the robot
//    through ground the wave went around.
#pragma once

#include <cstdint>
#include <vector>

#include "felis/planner/planner.h"

namespace felis::planner {

struct NeuralPlannerParams {
  double p_psp = 30.0;        // P^PSP (Table 4.1; 45-60 in the thesis's topological runs)
  double tau_ft = 10000.0;    // steps, FT PSP time constant (not given; long so that T_ij ~ cost)
  double gamma_syn = 0.05;    // Table 4.1
  double gamma_ref = 0.2;     // Table 4.1
  double refractory = 10.0;   // R, Table 4.1
  double theta = 0.8;         // Theta, Table 4.1
  double bt_weight = 2.0;     // X^w of an FT connection in BT (not given)
  double tau_bt = 2.0;        // steps, BT PSP time constant (not given; "short term impulse")
  double alpha_l = 0.3;       // Table 4.1
  double alpha_d = 0.7;       // Table 4.1
  double eta = 1.0;           // pruning threshold (not given), in units of gamma_inf
  double age_exponent = 0.5;  // alpha of Eq. 4.11, in [0, 1] (not given)
  double initial_age = 1.0;   // W0 (not given)
  double pruning_tolerance = 0.02;
  bool pruning = true;
  std::int64_t max_steps = std::int64_t{1} << 40;  // FT gives up after this many steps
  void validate() const;      // throws std::invalid_argument naming the field
};

// Firing of the FT wave: step at which each neuron fired (-1: never) and the neuron whose signal
// fired it (-1: none).
struct ForwardTransmission {
  std::vector<std::int64_t> fire_step;
  std::vector<std::int64_t> fired_by;
  std::size_t fired = 0;
  bool reached = false;
};

// Steps a signal of a neuron needs across a connection of map cost `cost` (its length times
// X_ext); -1 when out of range.
std::int64_t travel_steps(const NeuralPlannerParams& params, double cost);

// travel_steps of every connection of the graph, in its CSR order.
std::vector<std::int64_t> connection_steps(const NeuralPlannerParams& params, const PlanningGraph& graph);

// FT by the event queue; stops when `target` fires (target < 0: when no neuron can fire).
// `steps`: connection_steps() of the graph, or null to compute them on the way.
ForwardTransmission forward_transmission(const NeuralPlannerParams& params, const PlanningGraph& graph,
                                         std::uint32_t start, std::int64_t target,
                                         const std::vector<std::int64_t>* steps = nullptr);
// The literal clocked network: every step, every signal on a connection from a fired to an
// unfired neuron grows. O(steps x connections): for tests and small maps.
ForwardTransmission forward_transmission_clocked(const NeuralPlannerParams& params, const PlanningGraph& graph,
                                                 std::uint32_t start, std::int64_t target);

// BT with SP from `target` back to `start` over the FT connections. Returns the kept neurons,
// start first; `before` receives the neurons on the FT path. Empty when BT does not reach start.
std::vector<std::uint32_t> backward_transmission(const NeuralPlannerParams& params, const PlanningProblem& problem,
                                                 const ForwardTransmission& ft, std::uint32_t start,
                                                 std::uint32_t target, std::size_t* before = nullptr);

class NeuralPlanner : public Planner {
 public:
  explicit NeuralPlanner(NeuralPlannerParams params = {});
  std::string_view name() const override { return "neural"; }
  void setup(const PlanningProblem& problem) override;
  PlanResult solve(const PlanRequest& request) override;
  void clear() override;
  const NeuralPlannerParams& params() const { return params_; }

 private:
  NeuralPlannerParams params_;
  PlanningProblem problem_;
  std::vector<std::int64_t> steps_;   // connection_steps() of the graph at cost_version_
  std::vector<double> step_costs_;    // the costs steps_ were computed from
  std::uint64_t cost_version_ = 0;
};

}  // namespace felis::planner
