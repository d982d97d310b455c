// felis_optimize_mpi: `felis optimize` with the evaluations of each batch spread over MPI ranks
// (SPEC §6.5: several machines through an existing engine). Rank 0 runs the optimizer of
// felis_optimize; genome k of a batch goes to rank k mod size (rank 0 keeps its share), each rank
// evaluates its genomes on --threads threads and sends the fitness values back. Every rank parses
// the same command line and builds the same problem. The result equals the threaded run's for the
// same seed and options (evaluations are pure functions of the genome).
//
//   mpirun -np 4 felis_optimize_mpi gait --population 128 --generations 200 --threads 2 --seed 1
#include <mpi.h>

#include <cstdio>
#include <exception>
#include <iostream>
#include <vector>

#include <CLI/CLI.hpp>

#include "felis/optimize/command.h"

namespace opt = felis::optimize;

namespace {

constexpr int kTagCount = 1, kTagGenomes = 2, kTagFitness = 3;

class MpiEvaluator final : public opt::BatchEvaluator {
 public:
  MpiEvaluator(opt::BatchEvaluator& local, int size, std::size_t genes)
      : local_(local), size_(size), genes_(genes) {}

  void evaluate(const std::vector<opt::Genome>& genomes, std::vector<double>& fitness) override {
    fitness.assign(genomes.size(), 0.0);
    std::vector<std::vector<std::size_t>> share(static_cast<std::size_t>(size_));
    for (std::size_t k = 0; k < genomes.size(); ++k) share[k % static_cast<std::size_t>(size_)].push_back(k);
    for (int r = 1; r < size_; ++r) {
      const auto& idx = share[static_cast<std::size_t>(r)];
      const long n = static_cast<long>(idx.size());
      MPI_Send(&n, 1, MPI_LONG, r, kTagCount, MPI_COMM_WORLD);
      if (n == 0) continue;
      std::vector<double> flat;
      flat.reserve(idx.size() * genes_);
      for (std::size_t k : idx) flat.insert(flat.end(), genomes[k].begin(), genomes[k].end());
      MPI_Send(flat.data(), static_cast<int>(flat.size()), MPI_DOUBLE, r, kTagGenomes, MPI_COMM_WORLD);
    }
    std::vector<opt::Genome> mine;
    for (std::size_t k : share[0]) mine.push_back(genomes[k]);
    std::vector<double> f;
    local_.evaluate(mine, f);
    for (std::size_t i = 0; i < share[0].size(); ++i) fitness[share[0][i]] = f[i];
    for (int r = 1; r < size_; ++r) {
      const auto& idx = share[static_cast<std::size_t>(r)];
      if (idx.empty()) continue;
      std::vector<double> back(idx.size());
      MPI_Recv(back.data(), static_cast<int>(back.size()), MPI_DOUBLE, r, kTagFitness, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
      for (std::size_t i = 0; i < idx.size(); ++i) fitness[idx[i]] = back[i];
    }
  }
  std::size_t workers() const override { return local_.workers() * static_cast<std::size_t>(size_); }

  void stop() {
    const long stop = -1;
    for (int r = 1; r < size_; ++r) MPI_Send(&stop, 1, MPI_LONG, r, kTagCount, MPI_COMM_WORLD);
  }

 private:
  opt::BatchEvaluator& local_;
  int size_;
  std::size_t genes_;
};

void serve(opt::BatchEvaluator& local, std::size_t genes) {
  while (true) {
    long n = 0;
    MPI_Recv(&n, 1, MPI_LONG, 0, kTagCount, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (n < 0) return;
    if (n == 0) continue;
    std::vector<double> flat(static_cast<std::size_t>(n) * genes);
    MPI_Recv(flat.data(), static_cast<int>(flat.size()), MPI_DOUBLE, 0, kTagGenomes, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    std::vector<opt::Genome> genomes;
    for (long k = 0; k < n; ++k) {
      const auto* p = flat.data() + static_cast<std::size_t>(k) * genes;
      genomes.emplace_back(p, p + genes);
    }
    std::vector<double> f;
    local.evaluate(genomes, f);
    MPI_Send(f.data(), static_cast<int>(f.size()), MPI_DOUBLE, 0, kTagFitness, MPI_COMM_WORLD);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  opt::OptimizeCommand c;
  c.command_line = opt::command_line_of(argc, argv);
  CLI::App app{"felis_optimize_mpi: felis optimize with the evaluations spread over MPI ranks (rank 0 optimizes)"};
  opt::add_optimize_options(app, c);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = rank == 0 ? app.exit(e) : (e.get_exit_code() == 0 ? 0 : 2);
    MPI_Finalize();
    return rc == 0 ? 0 : 2;
  }
  int rc = 0;
  try {
    opt::finish_options(c);
    const opt::Problem problem = opt::make_problem(c);
    opt::ThreadPoolEvaluator local(problem, c.threads);
    if (rank == 0) {
      MpiEvaluator mpi(local, size, problem.genome.size());
      try {
        rc = opt::run_optimize(c, problem, mpi, std::cout, std::cerr);
      } catch (...) {
        mpi.stop();
        throw;
      }
      mpi.stop();
    } else {
      serve(local, problem.genome.size());
    }
  } catch (const std::exception& e) {
    std::cerr << "felis_optimize_mpi (rank " << rank << "): " << e.what() << "\n";
    MPI_Abort(MPI_COMM_WORLD, 1);
    return 1;
  }
  MPI_Finalize();
  return rc;
}
