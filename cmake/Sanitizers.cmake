# STRIDER_SANITIZE: the sanitizers built into every project target, a comma-separated list for
# -fsanitize= ("address,undefined" or "thread"; empty, the default, builds none). They ride on
# strider::sanitizers, an INTERFACE target that strider::warnings carries, so that every target
# that links the warnings links them too: compile and link flags alike.
set(STRIDER_SANITIZE "" CACHE STRING "Sanitizers for every project target: address,undefined or thread")

add_library(strider_sanitizers INTERFACE)
add_library(strider::sanitizers ALIAS strider_sanitizers)
# -fsanitize=A -fsanitize=B: as a list of flags, for targets and for the installed package.
set(STRIDER_SANITIZER_FLAGS "")

if(STRIDER_SANITIZE)
  string(REPLACE "," ";" sanitizers "${STRIDER_SANITIZE}")
  if("thread" IN_LIST sanitizers AND "address" IN_LIST sanitizers)
    message(FATAL_ERROR "STRIDER_SANITIZE: thread and address cannot be built together")
  endif()
  foreach(sanitizer IN LISTS sanitizers)
    list(APPEND STRIDER_SANITIZER_FLAGS -fsanitize=${sanitizer})
  endforeach()
  # Whole stacks in reports; an undefined-behaviour report stops the program, so it fails its test.
  target_compile_options(strider_sanitizers INTERFACE ${STRIDER_SANITIZER_FLAGS} -fno-omit-frame-pointer
                                                      -fno-sanitize-recover=all)
  target_link_options(strider_sanitizers INTERFACE ${STRIDER_SANITIZER_FLAGS})
  message(STATUS "strider: sanitizers ${STRIDER_SANITIZE}")
endif()
