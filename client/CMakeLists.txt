# strider::client — a thin, typed client of striderd over TCP or WebSocket.
find_package(Boost 1.81 REQUIRED CONFIG)
find_package(Threads REQUIRED)
add_library(strider_client
  src/client.cpp
  src/connection.cpp
)
add_library(strider::client ALIAS strider_client)
target_compile_features(strider_client PUBLIC cxx_std_20)
target_include_directories(strider_client PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
target_link_libraries(strider_client PUBLIC nlohmann_json::nlohmann_json PRIVATE Boost::headers Threads::Threads strider::warnings)
set_target_properties(strider_client PROPERTIES OUTPUT_NAME strider_client POSITION_INDEPENDENT_CODE ON)
