#include "felis/planner/neural_planner.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <queue>
#include <stdexcept>
#include <string>

#include "felis/planner/graph_search.h"

namespace felis::planner {

using Clock = std::chrono::steady_clock;

namespace {

void require(bool ok, const char* field, double value, const char* rule) {
  if (!ok)
    throw std::invalid_argument(std::string("neural planner: ") + field + ": " + std::to_string(value) + " " + rule);
}

// Energy released by a fired neuron over its first n steps: sum_{k=1..n} (P / tau) exp(-k / tau)
// (Eq. 4.5 and the release energy E_i of Th. 4.2.2).
double released_energy(const NeuralPlannerParams& p, std::int64_t n) {
  const double tau = p.tau_ft;
  return (p.p_psp / tau) * std::exp(-1.0 / tau) * (-std::expm1(-static_cast<double>(n) / tau)) / (-std::expm1(-1.0 / tau));
}

}  // namespace

void NeuralPlannerParams::validate() const {
  require(std::isfinite(p_psp) && p_psp > 0, "p_psp", p_psp, "must be > 0");
  require(std::isfinite(tau_ft) && tau_ft >= 1, "tau_ft", tau_ft, "must be >= 1 step");
  require(gamma_syn >= 0 && gamma_syn <= 1, "gamma_syn", gamma_syn, "must lie in [0, 1]");
  require(gamma_ref >= 0 && gamma_ref <= 1, "gamma_ref", gamma_ref, "must lie in [0, 1]");
  require(std::isfinite(refractory) && refractory > 0, "refractory", refractory, "must be > 0");
  require(theta > 0 && theta < 1, "theta", theta, "must lie in (0, 1) (tanh output)");
  require(std::isfinite(bt_weight) && bt_weight > 0, "bt_weight", bt_weight, "must be > 0");
  require(std::isfinite(tau_bt) && tau_bt > 0, "tau_bt", tau_bt, "must be > 0");
  require(alpha_l >= 0 && std::isfinite(alpha_l), "alpha_l", alpha_l, "must be >= 0");
  require(alpha_d >= 0 && std::isfinite(alpha_d), "alpha_d", alpha_d, "must be >= 0");
  require(eta >= 0 && std::isfinite(eta), "eta", eta, "must be >= 0");
  require(age_exponent >= 0 && age_exponent <= 1, "age_exponent", age_exponent, "must lie in [0, 1]");
  require(initial_age > 0 && std::isfinite(initial_age), "initial_age", initial_age, "must be > 0");
  require(pruning_tolerance >= 0 && std::isfinite(pruning_tolerance), "pruning_tolerance", pruning_tolerance,
          "must be >= 0");
  require(max_steps >= 1, "max_steps", static_cast<double>(max_steps), "must be >= 1");
  // A backward spike must cross an FT connection: tanh(bt_weight * exp(-1 / tau_bt)) >= theta.
  require(std::tanh(bt_weight * std::exp(-1.0 / tau_bt)) >= theta, "bt_weight", bt_weight,
          "is too weak for the backward spike to pass (tanh(bt_weight * exp(-1/tau_bt)) < theta)");
}

std::int64_t travel_steps(const NeuralPlannerParams& p, double cost) {
  if (!std::isfinite(cost) || cost < 0) return -1;
  if (cost <= 0) return 1;
  // Smallest n with released_energy(n) >= cost; the closed form, then a check on each side.
  const double tau = p.tau_ft;
  const double rho = cost * (-std::expm1(-1.0 / tau)) * tau / (p.p_psp * std::exp(-1.0 / tau));
  if (rho >= 1.0) return -1;
  std::int64_t n = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(-tau * std::log1p(-rho))));
  while (released_energy(p, n) < cost) ++n;
  while (n > 1 && released_energy(p, n - 1) >= cost) --n;
  return n;
}

std::vector<std::int64_t> connection_steps(const NeuralPlannerParams& p, const PlanningGraph& g) {
  std::vector<std::int64_t> steps(g.connections());
  for (std::size_t k = 0; k < steps.size(); ++k) steps[k] = travel_steps(p, g.costs[k]);
  return steps;
}

ForwardTransmission forward_transmission(const NeuralPlannerParams& p, const PlanningGraph& g, std::uint32_t start,
                                         std::int64_t target, const std::vector<std::int64_t>* steps) {
  assert(!steps || steps->size() == g.connections());
  ForwardTransmission ft;
  ft.fire_step.assign(g.size(), -1);
  ft.fired_by.assign(g.size(), -1);
  std::vector<std::int64_t> arrival(g.size(), std::numeric_limits<std::int64_t>::max());
  using Event = std::pair<std::int64_t, std::uint32_t>;  // (step, neuron)
  std::priority_queue<Event, std::vector<Event>, std::greater<>> queue;
  arrival[start] = 0;
  queue.emplace(0, start);
  while (!queue.empty()) {
    const auto [t, i] = queue.top();
    queue.pop();
    if (ft.fire_step[i] >= 0 || t != arrival[i]) continue;
    if (t > p.max_steps) break;
    ft.fire_step[i] = t;
    ++ft.fired;
    if (static_cast<std::int64_t>(i) == target) {
      ft.reached = true;
      break;
    }
    for (std::uint32_t k = g.offsets[i]; k < g.offsets[i + 1]; ++k) {
      const std::uint32_t j = g.targets[k];
      if (ft.fire_step[j] >= 0) continue;  // F_ij: i fired, j not
      const std::int64_t n = steps ? (*steps)[k] : travel_steps(p, g.costs[k]);
      if (n < 0) continue;
      const std::int64_t tj = t + n;
      if (tj < arrival[j] || (tj == arrival[j] && static_cast<std::int64_t>(i) < ft.fired_by[j])) {
        const bool earlier = tj < arrival[j];
        arrival[j] = tj;
        ft.fired_by[j] = i;
        if (earlier) queue.emplace(tj, j);
      }
    }
  }
  if (target < 0) ft.reached = true;
  return ft;
}

ForwardTransmission forward_transmission_clocked(const NeuralPlannerParams& p, const PlanningGraph& g,
                                                 std::uint32_t start, std::int64_t target) {
  ForwardTransmission ft;
  ft.fire_step.assign(g.size(), -1);
  ft.fired_by.assign(g.size(), -1);
  struct Signal {
    std::uint32_t from, to;
    double length, x_ext, x = 0;  // ||r_i - r_j||, X_ext per metre, signal strength X_ij (Eq. 4.1)
  };
  std::vector<Signal> active;
  const auto open_connections = [&](std::uint32_t i) {
    for (std::uint32_t k = g.offsets[i]; k < g.offsets[i + 1]; ++k) {
      const std::uint32_t j = g.targets[k];
      if (ft.fire_step[j] >= 0 || !std::isfinite(g.costs[k])) continue;
      const double length = std::max((g.positions[j] - g.positions[i]).norm(), 1e-12);
      active.push_back({i, j, length, g.costs[k] / length});
    }
  };
  ft.fire_step[start] = 0;
  ft.fired = 1;
  open_connections(start);
  if (static_cast<std::int64_t>(start) == target) ft.reached = true;
  std::vector<std::uint32_t> fired_now;
  for (std::int64_t t = 1; !ft.reached && !active.empty() && t <= p.max_steps; ++t) {
    fired_now.clear();
    for (auto& s : active) {
      // E_i at t_imp = t - t_i (Eq. 4.5 derivative); the potential force E_i / X_ext (Eq. 4.6).
      const double t_imp = static_cast<double>(t - ft.fire_step[s.from]);
      const double energy = (p.p_psp / p.tau_ft) * std::exp(-t_imp / p.tau_ft);
      s.x += energy / s.x_ext;
      if (ft.fire_step[s.to] < 0 && s.x >= s.length &&
          (ft.fired_by[s.to] < 0 || s.from < ft.fired_by[s.to])) {
        if (ft.fired_by[s.to] < 0) fired_now.push_back(s.to);
        ft.fired_by[s.to] = s.from;
      }
    }
    for (const auto j : fired_now) {
      ft.fire_step[j] = t;
      ++ft.fired;
      if (static_cast<std::int64_t>(j) == target) ft.reached = true;
    }
    std::erase_if(active, [&](const Signal& s) { return ft.fire_step[s.to] >= 0; });
    for (const auto j : fired_now) open_connections(j);
  }
  if (target < 0) ft.reached = true;
  return ft;
}

std::vector<std::uint32_t> backward_transmission(const NeuralPlannerParams& p, const PlanningProblem& problem,
                                                 const ForwardTransmission& ft, std::uint32_t start,
                                                 std::uint32_t target, std::size_t* before) {
  const PlanningGraph& g = *problem.graph;
  // The FT connections from the target back to the start: the only non-zero X^w of BT.
  std::vector<std::uint32_t> chain;
  for (std::int64_t v = target; v >= 0; v = v == static_cast<std::int64_t>(start) ? -1 : ft.fired_by[v]) {
    chain.push_back(static_cast<std::uint32_t>(v));
    if (chain.size() > g.size()) return {};
  }
  if (chain.back() != start) return {};
  if (before) *before = chain.size();
  const std::size_t m = chain.size();
  // BT neurons along the chain (Eq. 4.16-4.20); chain[k] receives from chain[k - 1].
  std::vector<double> h(m, 0.0), h_ref(m, 0.0), fired_at(m, -1.0);
  std::vector<char> spiking(m, 0);
  h[0] = 1.0;
  spiking[0] = 1;
  fired_at[0] = 0;
  const auto psp = [&](std::size_t k, double t) { return fired_at[k] < 0 ? 0.0 : std::exp(-(t - fired_at[k]) / p.tau_bt); };

  std::vector<std::uint32_t> kept{chain[0]};
  std::int64_t middle = -1;         // chain index of the neuron the spike passed last
  double cost_since_kept = 0;       // FT path cost from chain[middle] up to kept.back()
  const double unit = g.gamma_inf > 0 ? g.gamma_inf : 1.0;

  const auto connection_cost = [&](std::size_t k) {  // walking chain[k] -> chain[k - 1]
    return g.cost(chain[k], chain[k - 1]);
  };
  const auto decide = [&](std::size_t i, std::size_t k, double t) {
    // Eq. 4.13-4.15: j the last kept neuron, i the middle one, k the one that just fired.
    const Eigen::Vector3d rj = g.positions[kept.back()], ri = g.positions[chain[i]], rk = g.positions[chain[k]];
    const double beta_l = (rk - rj).norm() / unit;
    const Eigen::Vector3d n = (rk - rj).normalized();
    const Eigen::Vector3d rel = rk - ri;
    const double beta_d = (rel - rel.dot(n) * n).norm() / unit;
    const double eps = psp(i, t) * (p.alpha_l * beta_l + p.alpha_d * beta_d);
    const double mu = static_cast<double>((p.eta > eps) - (p.eta < eps));  // sgn(eta - eps)
    const double age = p.initial_age - std::pow(p.initial_age, p.age_exponent) * mu;  // Eq. 4.11 (4.12: factor 1)
    const double replaced = cost_since_kept + connection_cost(k);
    bool prune = p.pruning && age <= 0;
    if (prune) {
      const double shortcut = problem.map->segment_cost_from(g.ids[chain[k]], rj.head<2>());
      prune = std::isfinite(shortcut) && shortcut <= (1.0 + p.pruning_tolerance) * replaced;
    }
    if (prune) {
      cost_since_kept = replaced;
    } else {
      kept.push_back(chain[i]);
      cost_since_kept = connection_cost(k);
    }
  };

  constexpr std::size_t kSettled = 48;
  const auto max_steps = static_cast<std::int64_t>(4 * m + 16);
  for (std::int64_t t = 1; t <= max_steps && fired_at[m - 1] < 0; ++t) {
    const double tt = static_cast<double>(t);
    std::vector<std::size_t> fired_now;
    // Neurons ahead of the spike's front have no input and stay at rest; those it left more than
    // kSettled steps ago have decayed to rest (PSP exp(-kSettled / tau_bt), h_ref gamma_ref^kSettled).
    const std::size_t front = static_cast<std::size_t>(std::min<std::int64_t>(t, static_cast<std::int64_t>(m - 1)));
    const std::size_t begin = front > kSettled ? front - kSettled : 0;
    for (std::size_t k = begin; k <= front; ++k) {
      const double syn = p.gamma_syn * h[k] + (k > 0 ? p.bt_weight * psp(k - 1, tt) : 0.0);  // Eq. 4.18
      h_ref[k] = p.gamma_ref * h_ref[k] - (spiking[k] ? p.refractory : 0.0);                  // Eq. 4.19
      h[k] = std::tanh(syn + h_ref[k]);                                                       // Eq. 4.17
    }
    for (std::size_t k = begin; k <= front; ++k) {
      spiking[k] = h[k] >= p.theta;  // Eq. 4.16
      if (spiking[k] && fired_at[k] < 0) fired_now.push_back(k);
    }
    for (const auto k : fired_now) {
      fired_at[k] = tt;
      if (k == 1) {
        cost_since_kept = connection_cost(1);
        middle = 1;
        continue;
      }
      if (middle >= 0 && static_cast<std::size_t>(middle) + 1 == k) decide(static_cast<std::size_t>(middle), k, tt);
      middle = static_cast<std::int64_t>(k);
    }
  }
  if (fired_at[m - 1] < 0) return {};
  if (m > 1) kept.push_back(chain[m - 1]);
  std::reverse(kept.begin(), kept.end());
  return kept;
}

NeuralPlanner::NeuralPlanner(NeuralPlannerParams params) : params_(params) { params_.validate(); }

void NeuralPlanner::setup(const PlanningProblem& problem) {
  assert(problem.map && problem.graph);
  problem_ = problem;
  steps_ = connection_steps(params_, *problem.graph);
  step_costs_ = problem.graph->costs;
  cost_version_ = problem.graph->cost_version;
}

void NeuralPlanner::clear() {
  problem_ = {};
  steps_.clear();
  step_costs_.clear();
}

PlanResult NeuralPlanner::solve(const PlanRequest& request) {
  const auto t0 = Clock::now();
  PlanResult result;
  std::int64_t start = -1, goal = -1;
  if (!snap_endpoints(*problem_.graph, request, start, goal, result)) return result;
  const PlanningGraph& g = *problem_.graph;
  if (steps_.size() != g.connections()) {
    setup(problem_);
  } else if (cost_version_ != g.cost_version) {
    // After update_costs(): only the connections whose cost changed need their travel steps.
    for (std::size_t k = 0; k < steps_.size(); ++k)
      if (g.costs[k] != step_costs_[k]) {
        step_costs_[k] = g.costs[k];
        steps_[k] = travel_steps(params_, g.costs[k]);
      }
    cost_version_ = g.cost_version;
  }
  const auto ft = forward_transmission(params_, *problem_.graph, static_cast<std::uint32_t>(start), goal, &steps_);
  result.expanded = ft.fired;
  if (!ft.reached) {
    result.status = Status::kNoSolution;
    result.time = Clock::now() - t0;
    return result;
  }
  result.vertices = backward_transmission(params_, problem_, ft, static_cast<std::uint32_t>(start),
                                          static_cast<std::uint32_t>(goal), &result.neurons_before_pruning);
  if (result.vertices.empty()) {
    result.status = Status::kNoSolution;
    result.time = Clock::now() - t0;
    return result;
  }
  finish_path(problem_, result);
  result.status = Status::kExactSolution;
  result.time = Clock::now() - t0;
  return result;
}

}  // namespace felis::planner
