# strider::client — a thin, typed client of striderd over TCP or WebSocket; installed with a CMake
# package: find_package(strider) then target strider::client.
find_package(Boost 1.81 REQUIRED CONFIG)
find_package(Threads REQUIRED)
add_library(strider_client
  src/binary_frames.cpp
  src/client.cpp
  src/connection.cpp
)
add_library(strider::client ALIAS strider_client)
target_compile_features(strider_client PUBLIC cxx_std_20)
target_include_directories(strider_client PUBLIC
  "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>" "$<INSTALL_INTERFACE:include>")
target_link_libraries(strider_client
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE Boost::headers Threads::Threads $<BUILD_INTERFACE:strider::warnings>)
# A sanitized build's installed library needs the sanitizers' runtime in its users' links.
target_link_options(strider_client INTERFACE "$<INSTALL_INTERFACE:${STRIDER_SANITIZER_FLAGS}>")
set_target_properties(strider_client PROPERTIES OUTPUT_NAME strider_client EXPORT_NAME client POSITION_INDEPENDENT_CODE ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS strider_client EXPORT striderTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(strider_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/strider)
install(EXPORT striderTargets NAMESPACE strider:: DESTINATION ${strider_cmake_dir})
configure_package_config_file(striderConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/striderConfig.cmake
  INSTALL_DESTINATION ${strider_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/striderConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/striderConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/striderConfigVersion.cmake
  DESTINATION ${strider_cmake_dir})
