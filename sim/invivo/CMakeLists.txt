# jointsynth::sim::invivo — measured kinematics in, and the in-vivo validation.
jointsynth_add_room(
  SOURCES
    invivo.cc
    invivo_report.cc
    kinematics.cc
  PUBLIC jointsynth::sim::run
  PRIVATE nlohmann_json::nlohmann_json)
