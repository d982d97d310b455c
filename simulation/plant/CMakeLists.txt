# The Simbody plant (SPEC §5): the multibody model of the robot description in a World.
# Simbody's headers are C++17-only and appear in src/plant.cpp alone; the public headers are
# Simbody-free (Eigen only) and C++17-clean, so C++20 code links this library freely.
find_package(Simbody REQUIRED CONFIG)

felis_library(felis_sim_plant
  SOURCES src/plant.cpp src/servo_model.cpp src/contact_model.cpp
  PUBLIC_LINK felis_robot felis_sim_world Eigen3::Eigen
  PRIVATE_LINK SimTKsimbody SimTKmath SimTKcommon)
set_target_properties(felis_sim_plant PROPERTIES CXX_STANDARD 17 POSITION_INDEPENDENT_CODE ON)
# Debian's libsimbody is built without NDEBUG, and SimTK::StateImpl's layout depends on it:
# compiled with -DNDEBUG (Release, RelWithDebInfo), plant.cpp would crash in realizeTopology().
# EIGEN_NO_DEBUG keeps Eigen's asserts out of its inner loops all the same.
set_source_files_properties(src/plant.cpp PROPERTIES COMPILE_OPTIONS "-UNDEBUG;-DEIGEN_NO_DEBUG")

# Scripted joint-target motions (posture hold, open-loop trot) shared by the plant's tests and
# the simulation benchmark. Pure, no Simbody.
felis_library(felis_sim_scripted_motion
  SOURCES src/scripted_motion.cpp
  PUBLIC_LINK felis_robot)
set_target_properties(felis_sim_scripted_motion PROPERTIES CXX_STANDARD 17)
