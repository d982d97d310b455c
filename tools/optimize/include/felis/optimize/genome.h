// Genomes of the offline optimizers (SPEC §6.5): named real genes with bounds, some integer
// (e.g. r_1 in 1..6 of Th. Table 3.2), and the random source of the algorithms.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace felis::optimize {

struct Gene {
  std::string name;
  double lower = 0, upper = 1;  // inclusive bounds
  bool integer = false;         // values are the integers lower..upper
};

struct GenomeSpec {
  std::vector<Gene> genes;
  std::size_t size() const { return genes.size(); }
  std::vector<std::string> names() const;
  // Throws std::invalid_argument naming the gene (empty or duplicate name, lower > upper,
  // non-finite or, for an integer gene, non-integer bounds).
  void validate() const;
};

using Genome = std::vector<double>;

// Into the bounds; integer genes rounded to the nearest integer. Size must match (asserted).
void repair(const GenomeSpec& spec, Genome& genome);
bool feasible(const GenomeSpec& spec, const Genome& genome);

// xoshiro256** (Blackman & Vigna 2018) seeded by splitmix64: a fixed, fully specified sequence
// (unlike the <random> distributions) whose state fits in a checkpoint.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 1);
  std::uint64_t next();
  double uniform();                        // [0, 1)
  double uniform(double lo, double hi);    // [lo, hi)
  double normal();                         // N(0, 1), Box-Muller, no cached second value
  std::size_t below(std::size_t n);        // 0..n-1, n > 0
  std::array<std::uint64_t, 4> state() const { return s_; }
  void set_state(const std::array<std::uint64_t, 4>& s) { s_ = s; }

 private:
  std::array<std::uint64_t, 4> s_{};
};

}  // namespace felis::optimize
