# Tests of interfaces/robot: the robot description file and its loader.
felis_test(robot_description_test SOURCES robot_description_test.cpp LINK felis_robot)
felis_test(robot_description_errors_test SOURCES robot_description_errors_test.cpp LINK felis_robot)
