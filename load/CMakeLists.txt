# strider-load: a load generator for striderd, over strider::client.
find_package(Threads REQUIRED)
add_executable(strider-load strider_load.cpp)
target_link_libraries(strider-load PRIVATE strider::client Threads::Threads strider::warnings)
install(TARGETS strider-load RUNTIME DESTINATION bin)
