# orocos_kdl::orocos_kdl: Orocos KDL as a target, for the benchmarks and the KDL cross-check tests.
# KDL's package config sets only variables, so this wraps them. Included from bench/ and tests/; the
# targets are global and the file is read once, so both directories share this one definition.
include_guard(GLOBAL)

find_package(orocos_kdl 1.5 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE GLOBAL)
find_path(OROCOS_KDL_INCLUDE_DIR kdl/chainfksolverpos_recursive.hpp REQUIRED)
find_library(OROCOS_KDL_LIBRARY NAMES ${orocos_kdl_LIBRARIES} REQUIRED)
add_library(orocos_kdl::orocos_kdl UNKNOWN IMPORTED GLOBAL)
set_target_properties(orocos_kdl::orocos_kdl PROPERTIES
  IMPORTED_LOCATION "${OROCOS_KDL_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${OROCOS_KDL_INCLUDE_DIR}")
target_link_libraries(orocos_kdl::orocos_kdl INTERFACE Eigen3::Eigen)
