# Offline optimizers (SPEC §6.5, Th. 3.2.2): SSGA / SOEA over named genes, threaded evaluation,
# checkpoints; the locomotion problems (Eq. 3.21, 3.22) on tools/locomotion_episode.
felis_library(felis_optimize
  SOURCES src/genome.cpp src/problem.cpp src/optimizer.cpp src/locomotion_problems.cpp src/command.cpp
  PUBLIC_LINK felis_locomotion_episode felis_node_core
  PRIVATE_LINK yaml-cpp CLI11::CLI11 Threads::Threads)

# The same optimizer with the evaluations of each batch spread over MPI ranks.
find_package(MPI REQUIRED COMPONENTS CXX)
felis_executable(felis_optimize_mpi SOURCES src/optimize_mpi.cpp LINK felis_optimize MPI::MPI_CXX CLI11::CLI11)
