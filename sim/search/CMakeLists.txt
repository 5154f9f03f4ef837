# jointsynth::sim::search — the V0 search, the contact evaluator, Fletcher-Reeves, the step loop and tracking, the axis fit.
add_library(jointsynth_sim_search
  axis_fit.cc
  contact_evaluator.cc
  fletcher_reeves.cc
  path_search.cc
  pose_measure_fields.cc
  press_v0.cc
  volume_constraint.cc
)
add_library(jointsynth::sim::search ALIAS jointsynth_sim_search)
target_include_directories(jointsynth_sim_search PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_sim_search
  PUBLIC jointsynth::sim::scene jointsynth::voxel::contact jointsynth::bridge::collision
  PRIVATE jointsynth_warnings)
