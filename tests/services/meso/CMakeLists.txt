# Tests of the meso-scope cores and services.
felis_test(topology_matcher_test SOURCES topology_matcher_test.cpp LINK felis_localization)
