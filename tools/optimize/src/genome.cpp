#include "felis/optimize/genome.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>

namespace felis::optimize {

std::vector<std::string> GenomeSpec::names() const {
  std::vector<std::string> out;
  out.reserve(genes.size());
  for (const Gene& g : genes) out.push_back(g.name);
  return out;
}

void GenomeSpec::validate() const {
  if (genes.empty()) throw std::invalid_argument("genome: no genes");
  std::set<std::string> seen;
  for (const Gene& g : genes) {
    const auto fail = [&](const std::string& what) {
      throw std::invalid_argument("genome: gene '" + g.name + "': " + what);
    };
    if (g.name.empty()) fail("empty name");
    if (!seen.insert(g.name).second) fail("duplicate name");
    if (!std::isfinite(g.lower) || !std::isfinite(g.upper)) fail("bounds must be finite");
    if (g.lower > g.upper) fail("lower bound above upper bound");
    if (g.integer && (g.lower != std::round(g.lower) || g.upper != std::round(g.upper))) {
      fail("integer gene with non-integer bounds");
    }
  }
}

void repair(const GenomeSpec& spec, Genome& genome) {
  assert(genome.size() == spec.size());
  for (std::size_t i = 0; i < spec.size(); ++i) {
    const Gene& g = spec.genes[i];
    double v = std::isfinite(genome[i]) ? genome[i] : 0.5 * (g.lower + g.upper);
    if (g.integer) v = std::round(v);
    genome[i] = std::clamp(v, g.lower, g.upper);
  }
}

bool feasible(const GenomeSpec& spec, const Genome& genome) {
  if (genome.size() != spec.size()) return false;
  for (std::size_t i = 0; i < spec.size(); ++i) {
    const Gene& g = spec.genes[i];
    if (!(genome[i] >= g.lower && genome[i] <= g.upper)) return false;
    if (g.integer && genome[i] != std::round(genome[i])) return false;
  }
  return true;
}

namespace {
std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
}  // namespace

Rng::Rng(std::uint64_t seed) {
  std::uint64_t x = seed;
  for (auto& s : s_) s = splitmix64(x);
}

std::uint64_t Rng::next() {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
double Rng::uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

double Rng::normal() {
  const double u1 = 1.0 - uniform();  // (0, 1]
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

std::size_t Rng::below(std::size_t n) {
  assert(n > 0);
  const std::uint64_t range = n;
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % range;  // rejection: unbiased
  while (true) {
    const std::uint64_t x = next();
    if (x < limit) return static_cast<std::size_t>(x % range);
  }
}

}  // namespace felis::optimize
