# Benchmarks; each area's binary is listed in bench/run.

include("${PROJECT_SOURCE_DIR}/cmake/OrocosKdlTarget.cmake")

add_executable(bench_fk fk_bench.cpp)
target_link_libraries(bench_fk PRIVATE strider::motion strider::warnings orocos_kdl::orocos_kdl)

add_executable(bench_ik ik_bench.cpp)
target_link_libraries(bench_ik PRIVATE strider::motion strider::warnings orocos_kdl::orocos_kdl)

add_executable(bench_arclength arclength_bench.cpp)
target_link_libraries(bench_arclength PRIVATE strider::motion strider::warnings)

add_executable(bench_walk walk_bench.cpp)
target_link_libraries(bench_walk PRIVATE strider::motion strider::warnings)

add_executable(bench_stream_update stream_update_bench.cpp)
target_link_libraries(bench_stream_update PRIVATE strider::protocol strider::warnings)

add_executable(bench_gait gait_bench.cpp)
target_link_libraries(bench_gait PRIVATE strider::motion strider::warnings)
target_include_directories(bench_gait PRIVATE "${PROJECT_SOURCE_DIR}/tests/motion")  # the tests' humanoids

find_package(Boost 1.81 REQUIRED CONFIG)
add_executable(bench_server server_bench.cpp)
target_link_libraries(bench_server PRIVATE Boost::headers strider::motion strider::protocol strider::warnings)
target_compile_definitions(bench_server PRIVATE STRIDERD="$<TARGET_FILE:striderd>")
add_dependencies(bench_server striderd)
