# striderd — the network layer: moves bytes between clients and strider::protocol.
find_package(Boost 1.81 REQUIRED CONFIG)
find_package(Threads REQUIRED)

add_executable(striderd
  src/gait_report_page.cpp
  src/helping_workers.cpp
  src/main.cpp
  src/metrics.cpp
  src/server.cpp
  src/session.cpp
  src/web_files.cpp
  src/work_gate.cpp
)
include(GNUInstallDirs)
# The installed viewer, relative to the installed striderd, so that it is found under any prefix.
file(RELATIVE_PATH web_root_from_binary "/prefix/${CMAKE_INSTALL_BINDIR}" "/prefix/${CMAKE_INSTALL_DATADIR}/strider/web")
target_compile_definitions(striderd PRIVATE STRIDER_WEB_ROOT_FROM_BINARY="${web_root_from_binary}")
target_link_libraries(striderd PRIVATE strider::protocol Boost::headers Threads::Threads nlohmann_json::nlohmann_json
                                       strider::warnings)
install(TARGETS striderd RUNTIME DESTINATION bin)
