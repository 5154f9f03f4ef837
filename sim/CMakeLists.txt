# jointsynth::sim — poses, scene files, the contact search, the optimiser and the step loop.
add_library(jointsynth_sim
  pose.cc
  scene_file.cc
  scene_spec.cc
  fletcher_reeves.cc
  axis_fit.cc
  volume_constraint.cc
  scene.cc
  contact_evaluator.cc
  path_search.cc
  run_files.cc
  run_report.cc
  validation.cc
  phantom_validation.cc
  method_comparison.cc
  screw_phantom.cc
)
add_library(jointsynth::sim ALIAS jointsynth_sim)
target_compile_definitions(jointsynth_sim PUBLIC JOINTSYNTH_VERSION="${PROJECT_VERSION}")
target_include_directories(jointsynth_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_sim
  PUBLIC jointsynth::voxel jointsynth::bridge
  PRIVATE jointsynth_warnings tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
