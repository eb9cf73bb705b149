# The client examples, built with the project; tests/ runs them against a striderd.
add_executable(pose_request cpp/pose_request.cpp)
target_link_libraries(pose_request PRIVATE strider::client strider::warnings)
add_executable(game_server cpp/game_server.cpp)
target_link_libraries(game_server PRIVATE strider::client strider::warnings)
add_subdirectory(web)
