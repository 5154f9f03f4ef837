# jointsynth::sim::validation — the thesis synthetic cases and the screw-joint phantoms with known axes.
add_library(jointsynth_sim_validation
  phantom_validation.cc
  screw_phantom.cc
  validation.cc
)
add_library(jointsynth::sim::validation ALIAS jointsynth_sim_validation)
target_include_directories(jointsynth_sim_validation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_sim_validation
  PUBLIC jointsynth::sim::run
  PRIVATE jointsynth_warnings nlohmann_json::nlohmann_json)
