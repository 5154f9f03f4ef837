# jointsynth::sim::rom — range-of-motion maps: two DOFs on a grid, the others optimised per node.
add_library(jointsynth_sim_rom
  rom_files.cc
  rom_map.cc
  rom_run.cc
)
add_library(jointsynth::sim::rom ALIAS jointsynth_sim_rom)
target_include_directories(jointsynth_sim_rom PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_sim_rom
  PUBLIC jointsynth::sim::run jointsynth::sim::search jointsynth::bridge::render
  PRIVATE jointsynth_warnings nlohmann_json::nlohmann_json)
