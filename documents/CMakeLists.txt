# strider::documents — motion documents in JSON, read into and written from strider::motion specs;
# glTF 2.0 export of a skeleton's poses.
add_library(strider_documents
  src/gltf.cpp
  src/motion_document.cpp
)
add_library(strider::documents ALIAS strider_documents)
target_compile_features(strider_documents PUBLIC cxx_std_20)
target_include_directories(strider_documents PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
target_link_libraries(strider_documents
  PUBLIC strider::motion
  PRIVATE nlohmann_json::nlohmann_json strider::warnings)
set_target_properties(strider_documents PROPERTIES OUTPUT_NAME strider_documents POSITION_INDEPENDENT_CODE ON)
