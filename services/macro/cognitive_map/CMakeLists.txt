# The cognitive map (Th. 4.1): CGAL 2.5D Delaunay triangulation with embodiment traversability.
# CGAL's headers stay in src/cognitive_map.cpp.
find_package(CGAL 5.5 REQUIRED)
felis_library(felis_cognitive_map
  SOURCES src/cognitive_map.cpp
  PUBLIC_LINK Eigen3::Eigen
  PRIVATE_LINK CGAL::CGAL)
