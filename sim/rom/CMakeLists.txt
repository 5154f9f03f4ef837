# jointsynth::sim::rom — range-of-motion maps: two DOFs on a grid, the others optimised per node.
jointsynth_add_room(
  SOURCES
    rom_files.cc
    rom_map.cc
    rom_page.cc
    rom_run.cc
  PUBLIC jointsynth::sim::run jointsynth::sim::search jointsynth::bridge::render
  PRIVATE nlohmann_json::nlohmann_json)
