# Dynamixel HAL: codec unit tests, bus master against the pty emulator, the service as a process.
felis_test(dynamixel_protocol_test SOURCES protocol_test.cpp LINK felis_dynamixel_protocol)
felis_test(dynamixel_bus_master_test SOURCES bus_master_test.cpp
  LINK felis_dynamixel_bus felis_dynamixel_emulator_lib TIMEOUT 60)
felis_test(dynamixel_joint_core_test SOURCES joint_core_test.cpp LINK felis_dynamixel_core)
foreach(t hal_rate hal_integration)
  felis_test(dynamixel_${t}_test SOURCES ${t}_test.cpp
    LINK felis_dynamixel_emulator_lib felis_dynamixel_protocol felis_robot felis_ipc felis_msgs felis_registry felis_process
    NETNS TIMEOUT 180)
  target_compile_definitions(dynamixel_${t}_test PRIVATE FELIS_HAL_DYNAMIXEL="$<TARGET_FILE:felis_hal_dynamixel>")
  add_dependencies(dynamixel_${t}_test felis_hal_dynamixel)
endforeach()
felis_test(dynamixel_emulator_test SOURCES emulator_test.cpp
  LINK felis_dynamixel_bus felis_dynamixel_emulator_lib TIMEOUT 60)
# The 200 Hz bus needs the cores the robot PC would give it: beside the other tests (-j2, load ~8)
# a CI run lost 24 % of the periods to scheduling where alone it loses 4-12 %.
set_tests_properties(dynamixel_hal_rate_test PROPERTIES RUN_SERIAL TRUE)
