# strider — the command-line tool: inspect humanoids, pose them, walk them and report on the walk.
add_executable(strider strider.cpp)
target_link_libraries(strider PRIVATE strider::motion strider::report strider::documents nlohmann_json::nlohmann_json strider::warnings)
install(TARGETS strider RUNTIME DESTINATION bin)
