# strider::report — pages people look at, drawn from the motion library's measurements; no
# networking, no JSON.

add_library(strider_report src/gait_report.cpp)
add_library(strider::report ALIAS strider_report)
target_compile_features(strider_report PUBLIC cxx_std_20)
target_include_directories(strider_report PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
target_link_libraries(strider_report PUBLIC strider::motion PRIVATE strider::warnings)
set_target_properties(strider_report PROPERTIES OUTPUT_NAME strider_report POSITION_INDEPENDENT_CODE ON)
