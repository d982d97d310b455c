# systemd units for the robot PC, generated from stack files.
felis_library(felis_deploy SOURCES src/systemd.cpp PUBLIC_LINK felis_launch)
