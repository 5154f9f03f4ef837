# jointsynth::bridge — the third-party engines behind our own types (bridge/README.md): no bt*/fcl::/GL
# type leaves these rooms' headers.
add_subdirectory(collision)
add_subdirectory(render)

add_library(jointsynth_bridge INTERFACE)
add_library(jointsynth::bridge ALIAS jointsynth_bridge)
target_link_libraries(jointsynth_bridge INTERFACE jointsynth::bridge::collision jointsynth::bridge::render)
