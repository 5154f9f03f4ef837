# jointsynth::sim::invivo — measured kinematics in, and the in-vivo validation.
add_library(jointsynth_sim_invivo
  invivo.cc
  kinematics.cc
)
add_library(jointsynth::sim::invivo ALIAS jointsynth_sim_invivo)
target_include_directories(jointsynth_sim_invivo PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_sim_invivo
  PUBLIC jointsynth::sim::run
  PRIVATE jointsynth_warnings nlohmann_json::nlohmann_json)
