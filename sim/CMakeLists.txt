# jointsynth::sim — the method (sim/README.md): scene -> search -> run -> validation (and run -> invivo), one way.
add_subdirectory(scene)
add_subdirectory(search)
add_subdirectory(run)
add_subdirectory(validation)
add_subdirectory(invivo)
add_subdirectory(rom)

add_library(jointsynth_sim INTERFACE)
add_library(jointsynth::sim ALIAS jointsynth_sim)
target_link_libraries(jointsynth_sim INTERFACE jointsynth::sim::scene jointsynth::sim::search jointsynth::sim::run
                      jointsynth::sim::validation jointsynth::sim::invivo jointsynth::sim::rom)
