felis_test(optimize_algorithms_test SOURCES optimizer_test.cpp LINK felis_optimize TIMEOUT 120)
felis_test(optimize_locomotion_problems_test SOURCES locomotion_problems_test.cpp LINK felis_optimize TIMEOUT 120)
# Two MPI ranks on loopback only (btl self,vader; oob and btl_tcp restricted to lo), inside a
# private network namespace.
felis_test(optimize_mpi_test SOURCES mpi_test.cpp LINK felis_process NETNS TIMEOUT 120)
find_program(FELIS_MPIRUN mpirun REQUIRED)
target_compile_definitions(optimize_mpi_test PRIVATE FELIS_MPIRUN="${FELIS_MPIRUN}"
  FELIS_OPTIMIZE_MPI="$<TARGET_FILE:felis_optimize_mpi>" FELIS_CLI="$<TARGET_FILE:felis>")
add_dependencies(optimize_mpi_test felis_optimize_mpi felis)
target_compile_definitions(optimize_locomotion_problems_test PRIVATE
  FELIS_OPTIMIZED_DIR="${PROJECT_SOURCE_DIR}/services/micro/locomotion/config/optimized"
  FELIS_GAIT_SWEEP_SCENARIO="${PROJECT_SOURCE_DIR}/simulation/scenarios/gait_sweep.yaml")
