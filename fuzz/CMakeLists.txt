# Fuzz targets: each NAME_fuzz.cpp defines LLVMFuzzerTestOneInput over one input format, and
# corpus/NAME/ holds its seeds. With STRIDER_FUZZ (clang) each is a libFuzzer binary NAME_fuzz, run
# by fuzz/run; with the tests each is a replay of its corpus NAME_replay, a ctest fuzz_replay_NAME,
# so every input that once found a fault keeps proving its fix.

set(fuzz_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

function(strider_fuzz_target name)
  if(STRIDER_FUZZ)
    add_executable(${name}_fuzz ${name}_fuzz.cpp)
    target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
    set(target ${name}_fuzz)
  else()
    add_executable(${name}_replay ${name}_fuzz.cpp replay_main.cpp)
    add_test(NAME fuzz_replay_${name} COMMAND ${name}_replay ${fuzz_corpus}/${name})
    set(target ${name}_replay)
  endif()
  target_link_libraries(${target} PRIVATE ${ARGN} strider::warnings)
  set(fuzz_target ${target} PARENT_SCOPE)
endfunction()

if(STRIDER_FUZZ OR STRIDER_BUILD_TESTS)
  # humanoid.load's "file" reads these, copied into one models directory: one file of each kind, the
  # CMU walk cut to 3 frames so that loading it stays cheap.
  set(request_models_dir ${CMAKE_CURRENT_BINARY_DIR}/request_models)
  foreach(model IN ITEMS models/little.xml tests/data/hanim/BoxMan.x3d fuzz/corpus/humanoid_xml/cmu_07_04_walk_3_frames.bvh)
    get_filename_component(name ${model} NAME)
    configure_file(${PROJECT_SOURCE_DIR}/${model} ${request_models_dir}/${name} COPYONLY)
  endforeach()
  strider_fuzz_target(request strider::protocol nlohmann_json::nlohmann_json)
  target_compile_definitions(${fuzz_target} PRIVATE STRIDER_FUZZ_MODELS_DIR="${request_models_dir}")
  strider_fuzz_target(humanoid_xml strider::motion)
  strider_fuzz_target(motion_document strider::documents)
  strider_fuzz_target(frame_decoder strider::client)
  # The lean request reader is the protocol's own (protocol/src), held to the general one by the
  # agreement the tests use.
  strider_fuzz_target(lean_reader strider::protocol nlohmann_json::nlohmann_json)
  target_include_directories(${fuzz_target} PRIVATE ${PROJECT_SOURCE_DIR}/protocol/src ${PROJECT_SOURCE_DIR}/tests/protocol)
endif()
