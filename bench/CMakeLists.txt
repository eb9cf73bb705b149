# Benchmarks; each area's binary is listed in bench/run.

# Orocos KDL's package config sets only variables; wrap them in a target.
find_package(orocos_kdl 1.5 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_path(OROCOS_KDL_INCLUDE_DIR kdl/chainfksolverpos_recursive.hpp REQUIRED)
find_library(OROCOS_KDL_LIBRARY NAMES ${orocos_kdl_LIBRARIES} REQUIRED)
add_library(orocos_kdl::orocos_kdl UNKNOWN IMPORTED)
set_target_properties(orocos_kdl::orocos_kdl PROPERTIES
  IMPORTED_LOCATION "${OROCOS_KDL_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${OROCOS_KDL_INCLUDE_DIR}")
target_link_libraries(orocos_kdl::orocos_kdl INTERFACE Eigen3::Eigen)

add_executable(bench_fk fk_bench.cpp)
target_link_libraries(bench_fk PRIVATE strider::motion strider::warnings orocos_kdl::orocos_kdl)
