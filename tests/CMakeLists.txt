find_package(Catch2 2.13 REQUIRED)
include(Catch)

# The label `threads` marks the tests that run threads: in one process, or in a striderd they start
# (the striderd of this build). scripts/sanitize.sh runs them under ThreadSanitizer.

add_library(strider_test_main OBJECT test_main.cpp)
target_link_libraries(strider_test_main PUBLIC Catch2::Catch2)

# Read by tests/sanitized.h.
if(STRIDER_SANITIZE)
  add_compile_definitions(STRIDER_SANITIZED)
endif()

add_executable(motion_tests
  motion/bvh_test.cpp
  motion/clip_test.cpp
  motion/curve_test.cpp
  motion/forward_kinematics_test.cpp
  motion/gait_analysis_test.cpp
  motion/gait_parameters_test.cpp
  motion/hanim_x3d_test.cpp
  motion/humanoid_xml_test.cpp
  motion/jacobian_ik_test.cpp
  motion/joint_limits_test.cpp
  motion/keyframed_motion_test.cpp
  motion/limb_ik_test.cpp
  motion/limb_ik_unreachable_test.cpp
  motion/skeleton_test.cpp
  motion/timed_curve_test.cpp
  motion/walk_test.cpp
)
target_link_libraries(motion_tests PRIVATE strider_test_main strider::motion strider::warnings)
target_compile_definitions(motion_tests PRIVATE
  STRIDER_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  STRIDER_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
catch_discover_tests(motion_tests)

add_executable(report_tests report/gait_report_test.cpp)
target_link_libraries(report_tests PRIVATE strider_test_main strider::report strider::warnings)
catch_discover_tests(report_tests)

add_executable(document_tests documents/gltf_test.cpp documents/motion_document_test.cpp)
target_link_libraries(document_tests PRIVATE strider_test_main strider::documents nlohmann_json::nlohmann_json strider::warnings)
target_compile_definitions(document_tests PRIVATE STRIDER_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
catch_discover_tests(document_tests)

find_package(Threads REQUIRED)
add_executable(protocol_tests protocol/service_test.cpp protocol/stream_test.cpp protocol/json_document_test.cpp
  protocol/lean_ik_test.cpp)
target_link_libraries(protocol_tests PRIVATE strider_test_main strider::protocol strider::documents strider::client
  nlohmann_json::nlohmann_json Threads::Threads strider::warnings)
# json_document_test holds the lean request reader to the general one, both the protocol's own.
target_include_directories(protocol_tests PRIVATE ${PROJECT_SOURCE_DIR}/protocol/src)
target_compile_definitions(protocol_tests PRIVATE STRIDER_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  STRIDER_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
catch_discover_tests(protocol_tests PROPERTIES LABELS threads)

# Replaces global operator new to count allocations, so it is a program of its own.
add_executable(no_allocation_tests no_allocation_test.cpp)
target_link_libraries(no_allocation_tests PRIVATE strider_test_main strider::motion strider::protocol strider::warnings)
# Its operator delete frees with free() what its operator new took with malloc(); g++ 12 at -O3, once
# it has inlined them, takes the pair for new and free.
target_compile_options(no_allocation_tests PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-mismatched-new-delete>)
catch_discover_tests(no_allocation_tests)

add_executable(cli_tests cli/strider_cli_test.cpp)
target_link_libraries(cli_tests PRIVATE strider_test_main nlohmann_json::nlohmann_json strider::warnings)
target_compile_definitions(cli_tests PRIVATE
  STRIDER_CLI="$<TARGET_FILE:strider>" STRIDER_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  STRIDER_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
add_dependencies(cli_tests strider)
catch_discover_tests(cli_tests)

# Cross-checks against Orocos KDL, a program of its own so that only it needs KDL.
include("${PROJECT_SOURCE_DIR}/cmake/OrocosKdlTarget.cmake")
add_executable(limb_ik_kdl_tests motion/limb_ik_kdl_test.cpp)
target_link_libraries(limb_ik_kdl_tests PRIVATE strider_test_main strider::motion strider::warnings orocos_kdl::orocos_kdl)
target_include_directories(limb_ik_kdl_tests PRIVATE "${PROJECT_SOURCE_DIR}/bench")
catch_discover_tests(limb_ik_kdl_tests)

# PROTOCOL.md's examples against the protocol's JSON Schemas (needs python3-jsonschema).
add_test(NAME protocol_examples_match_schemas COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/proto/check_examples.py)

# The real striderd on free loopback ports, over TCP, HTTP and WebSocket.
find_package(Boost 1.81 REQUIRED CONFIG)
add_executable(striderd_tests server/striderd_test.cpp)
target_link_libraries(striderd_tests PRIVATE strider_test_main Boost::headers Threads::Threads
                                             nlohmann_json::nlohmann_json strider::warnings)
target_compile_definitions(striderd_tests PRIVATE STRIDERD="$<TARGET_FILE:striderd>" STRIDER_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  STRIDER_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
add_dependencies(striderd_tests striderd)
# Their traffic is logged and then held against the schemas.
set(STRIDER_TRAFFIC_LOG "${CMAKE_CURRENT_BINARY_DIR}/striderd_traffic.jsonl")
add_test(NAME striderd_traffic_log_cleared COMMAND ${CMAKE_COMMAND} -E rm -f "${STRIDER_TRAFFIC_LOG}")
set_tests_properties(striderd_traffic_log_cleared PROPERTIES FIXTURES_SETUP striderd_traffic_cleared)
catch_discover_tests(striderd_tests TEST_SPEC "~[alone]" PROPERTIES
  ENVIRONMENT "STRIDER_TRAFFIC_LOG=${STRIDER_TRAFFIC_LOG}"
  FIXTURES_REQUIRED striderd_traffic_cleared
  FIXTURES_SETUP striderd_traffic
  LABELS threads)
# Tests tagged [alone] load every core for seconds, which would starve the others' streams: run by
# themselves.
add_test(NAME striderd_tests_that_load_every_core COMMAND striderd_tests "[alone]")
set_tests_properties(striderd_tests_that_load_every_core PROPERTIES RUN_SERIAL TRUE LABELS threads)
add_test(NAME striderd_traffic_matches_schemas
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/proto/check_traffic.py "${STRIDER_TRAFFIC_LOG}")
set_tests_properties(striderd_traffic_matches_schemas PROPERTIES FIXTURES_REQUIRED striderd_traffic LABELS threads)

# Hostile clients against the real striderd while two healthy streams count their frames: each
# test alone, since their rates are measured.
add_executable(striderd_hardening_tests server/hardening_test.cpp)
target_link_libraries(striderd_hardening_tests PRIVATE strider_test_main Boost::headers Threads::Threads
                                                       nlohmann_json::nlohmann_json strider::warnings)
target_compile_definitions(striderd_hardening_tests PRIVATE STRIDERD="$<TARGET_FILE:striderd>")
add_dependencies(striderd_hardening_tests striderd)
catch_discover_tests(striderd_hardening_tests TEST_PREFIX "hardening: " PROPERTIES RUN_SERIAL TRUE)

# strider::client against the real striderd.
add_executable(client_tests client/client_test.cpp)
target_link_libraries(client_tests PRIVATE strider_test_main strider::client Boost::headers Threads::Threads strider::warnings)
target_compile_definitions(client_tests PRIVATE STRIDERD="$<TARGET_FILE:striderd>")
add_dependencies(client_tests striderd)
catch_discover_tests(client_tests PROPERTIES LABELS threads)

# Replicas behind Debian's nginx (scripts/install-deps.sh --tests), with docker/nginx.conf.
find_program(NGINX nginx PATHS /usr/sbin REQUIRED)
add_executable(replicas_tests client/replicas_test.cpp)
target_link_libraries(replicas_tests PRIVATE strider_test_main strider::client Boost::headers Threads::Threads strider::warnings)
target_compile_definitions(replicas_tests PRIVATE STRIDERD="$<TARGET_FILE:striderd>" NGINX="${NGINX}"
                                                  NGINX_CONF="${PROJECT_SOURCE_DIR}/docker/nginx.conf"
                                                  LITTLE_XML="${PROJECT_SOURCE_DIR}/models/little.xml")
add_dependencies(replicas_tests striderd)
catch_discover_tests(replicas_tests PROPERTIES LABELS threads)

# A user's project built against the installed package (find_package(strider), strider::client).
add_test(NAME client_package_builds_a_consumer
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/client/consumer_test.sh ${PROJECT_BINARY_DIR} $<TARGET_FILE:striderd>)

# The installed striderd finds the installed viewer, wherever the prefix.
add_test(NAME installed_striderd_serves_the_installed_viewer
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/server/installed_viewer_test.sh ${PROJECT_BINARY_DIR})

# The C++ client examples against a striderd on a free port.
add_test(NAME client_examples_run
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/client/examples_test.sh $<TARGET_FILE:striderd>
          $<TARGET_FILE:pose_request> $<TARGET_FILE:game_server>)

# strider-load against a striderd on a free port.
add_test(NAME strider_load_reports_the_load
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/client/load_test.sh $<TARGET_FILE:striderd> $<TARGET_FILE:strider-load>)

# The Python client example (needs python3-websockets) against a striderd on free ports.
add_test(NAME python_client_example_runs
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/client/python_example_test.sh $<TARGET_FILE:striderd>
          ${PROJECT_SOURCE_DIR}/client-examples/python/pose_and_stream.py)
set_tests_properties(client_package_builds_a_consumer installed_striderd_serves_the_installed_viewer
  client_examples_run strider_load_reports_the_load python_client_example_runs PROPERTIES LABELS threads)

find_program(NPM npm REQUIRED)
# npm_packages(TARGET DIRECTORY WHAT): TARGET installs what tests/DIRECTORY/package-lock.json pins
# (npm ci) into the build tree's DIRECTORY/node_modules, where DIRECTORY's tests find it (NODE_PATH).
function(npm_packages target directory what)
  set(prefix ${CMAKE_CURRENT_BINARY_DIR}/${directory})
  set(stamp ${prefix}/node_modules/.package-lock.json)
  add_custom_command(OUTPUT ${stamp}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${prefix}
    COMMAND ${CMAKE_COMMAND} -E copy package.json package-lock.json ${prefix}
    COMMAND ${NPM} ci --prefix ${prefix} --no-audit --no-fund --loglevel=error
    DEPENDS ${directory}/package.json ${directory}/package-lock.json
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${directory}
    COMMENT "npm ci: ${what}")
  add_custom_target(${target} ALL DEPENDS ${stamp})
endfunction()

# The web viewer in headless Chromium (Debian's chromium; playwright-core from the npm registry,
# pinned by tests/web/package-lock.json), served by a striderd on free ports. The screenshot it
# takes is kept in test-artifacts/.
npm_packages(viewer_test_browser_driver web "playwright-core for the viewer's test")
add_test(NAME web_viewer_walks_in_chromium
  COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/web/viewer_test.cjs $<TARGET_FILE:striderd> ${PROJECT_BINARY_DIR}/web
          ${PROJECT_BINARY_DIR}/test-artifacts/viewer.png)
# Software WebGL takes a core or more for seconds: run alone, so the others' streams keep their ticks.
set_tests_properties(web_viewer_walks_in_chromium PROPERTIES ENVIRONMENT "NODE_PATH=${CMAKE_CURRENT_BINARY_DIR}/web/node_modules"
                                                             RUN_SERIAL TRUE LABELS threads)

# The Kubernetes manifests of deploy/k8s/ against the Kubernetes API's schemas (kubernetes-models,
# pinned by tests/deploy/package-lock.json).
npm_packages(deploy_test_packages deploy "kubernetes-models for the manifests' test")
add_test(NAME k8s_manifests_valid COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/deploy/k8s_manifests_valid.cjs ${PROJECT_SOURCE_DIR})
set_tests_properties(k8s_manifests_valid PROPERTIES ENVIRONMENT "NODE_PATH=${CMAKE_CURRENT_BINARY_DIR}/deploy/node_modules")

# strider's exports read back by other tools under Node: Khronos's glTF validator and three.js's
# loaders (pinned by tests/interchange/package-lock.json). Each script of interchange_scripts is a
# test, run as `node SCRIPT STRIDER MODELS_DIR`.
npm_packages(interchange_test_packages interchange "three and gltf-validator for the interchange tests")
set(interchange_scripts
  gltf_validates.cjs  # strider walk/motion --gltf through the glTF validator
  gltf_three.mjs      # a walk's .glb played by three.js against strider's own joint positions
  bvh_three.mjs       # a walk's BVH played by three.js's BVHLoader against the same positions
)
foreach(script IN LISTS interchange_scripts)
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME interchange_${name}
    COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/interchange/${script} $<TARGET_FILE:strider> ${PROJECT_SOURCE_DIR}/models)
  set_tests_properties(interchange_${name} PROPERTIES ENVIRONMENT "NODE_PATH=${CMAKE_CURRENT_BINARY_DIR}/interchange/node_modules")
endforeach()
