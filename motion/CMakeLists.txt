# strider::motion — skeletons, kinematics and motion; no networking, no JSON.

file(READ "${PROJECT_SOURCE_DIR}/models/little.xml" LITTLE_HUMANOID_XML)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/models/little.xml")
configure_file(src/little_humanoid_xml.h.in "${CMAKE_CURRENT_BINARY_DIR}/generated/little_humanoid_xml.h" @ONLY)
file(READ "${PROJECT_SOURCE_DIR}/models/normal_gait.mot" NORMAL_GAIT_MOT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/models/normal_gait.mot")
configure_file(src/normal_gait_mot.h.in "${CMAKE_CURRENT_BINARY_DIR}/generated/normal_gait_mot.h" @ONLY)

add_library(strider_motion
  src/bvh.cpp
  src/circle_constraints.cpp
  src/clip.cpp
  src/curve.cpp
  src/default_humanoid.cpp
  src/foot.cpp
  src/gait_analysis.cpp
  src/gait_parameters.cpp
  src/hanim_names.cpp
  src/hanim_x3d.cpp
  src/humanoid_file.cpp
  src/humanoid_xml.cpp
  src/jacobian_ik.cpp
  src/joint_limits.cpp
  src/keyframed_motion.cpp
  src/limb_ik.cpp
  src/pose.cpp
  src/reach_boundary.cpp
  src/skeleton.cpp
  src/timed_curve.cpp
  src/walk.cpp
)
add_library(strider::motion ALIAS strider_motion)
target_compile_features(strider_motion PUBLIC cxx_std_20)
target_include_directories(strider_motion
  PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>"
  PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/generated")
target_link_libraries(strider_motion PUBLIC glm::glm PRIVATE tinyxml2::tinyxml2 strider::warnings)
# Nothing here reads errno, so square roots need no call-out for it on the hot paths.
target_compile_options(strider_motion PRIVATE -fno-math-errno)
set_target_properties(strider_motion PROPERTIES OUTPUT_NAME strider_motion POSITION_INDEPENDENT_CODE ON)
# In the fuzz build the numeric kernels keep their edge coverage but not the tracing of their
# comparisons (loop bounds, joint counts), which guides a fuzzer nowhere and took half of a
# gait.report's time. The readers of files (bvh, hanim_x3d, humanoid_xml, humanoid_file) keep it.
if(STRIDER_FUZZ)
  set_source_files_properties(
    src/circle_constraints.cpp src/clip.cpp src/curve.cpp src/foot.cpp src/gait_analysis.cpp
    src/gait_parameters.cpp src/jacobian_ik.cpp src/joint_limits.cpp src/keyframed_motion.cpp
    src/limb_ik.cpp src/pose.cpp src/reach_boundary.cpp src/skeleton.cpp src/timed_curve.cpp src/walk.cpp
    PROPERTIES COMPILE_OPTIONS -fno-sanitize-coverage=trace-cmp)
endif()
