# strider::protocol — the request/reply operations of the server: JSON requests turned into motion
# library calls and their results into JSON replies; no sockets.
add_library(strider_protocol
  src/clip_player.cpp
  src/fault.cpp
  src/fields.cpp
  src/frame_coding.cpp
  src/humanoid_operations.cpp
  src/humanoid_registry.cpp
  src/json_document.cpp
  src/json_text.cpp
  src/kinematics_operations.cpp
  src/motion_fields.cpp
  src/report_operations.cpp
  src/request_text.cpp
  src/sampling_operations.cpp
  src/service.cpp
  src/stream.cpp
  src/stream_operations.cpp
  src/walk_fields.cpp
)
add_library(strider::protocol ALIAS strider_protocol)
target_compile_features(strider_protocol PUBLIC cxx_std_20)
target_include_directories(strider_protocol PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
target_link_libraries(strider_protocol
  PUBLIC strider::motion
  PRIVATE strider::documents strider::report nlohmann_json::nlohmann_json strider::warnings)
target_compile_definitions(strider_protocol PRIVATE STRIDER_VERSION="${PROJECT_VERSION}")
set_target_properties(strider_protocol PROPERTIES OUTPUT_NAME strider_protocol POSITION_INDEPENDENT_CODE ON)
