# jointsynth::sim::validation — the thesis synthetic cases and the screw-joint phantoms with known axes.
jointsynth_add_room(
  SOURCES
    phantom_validation.cc
    screw_phantom.cc
    validation.cc
  PUBLIC jointsynth::sim::run
  PRIVATE nlohmann_json::nlohmann_json)
