# striderd — the network layer: moves bytes between clients and strider::protocol.
find_package(Boost 1.81 REQUIRED CONFIG)
find_package(Threads REQUIRED)

add_executable(striderd
  src/gait_report_page.cpp
  src/main.cpp
  src/metrics.cpp
  src/server.cpp
  src/session.cpp
  src/web_files.cpp
  src/work_gate.cpp
)
include(GNUInstallDirs)
target_compile_definitions(striderd PRIVATE STRIDER_INSTALLED_WEB_ROOT="${CMAKE_INSTALL_FULLDATADIR}/strider/web")
target_link_libraries(striderd PRIVATE strider::protocol Boost::headers Threads::Threads nlohmann_json::nlohmann_json
                                       strider::warnings)
install(TARGETS striderd RUNTIME DESTINATION bin)
