# strider — the command-line tool: inspect humanoids, pose them.
add_executable(strider strider.cpp)
target_link_libraries(strider PRIVATE strider::motion strider::documents nlohmann_json::nlohmann_json strider::warnings)
install(TARGETS strider RUNTIME DESTINATION bin)
