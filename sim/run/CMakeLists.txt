# jointsynth::sim::run — run folders (each reader beside its writer), the report, comparisons, VTK export.
add_library(jointsynth_sim_run
  bench.cc
  body_surfaces.cc
  method_comparison.cc
  opensim_export.cc
  run_files.cc
  run_report.cc
  scene_surfaces.cc
  simulation.cc
  transforms_csv.cc
  vtk_export.cc
)
add_library(jointsynth::sim::run ALIAS jointsynth_sim_run)
target_include_directories(jointsynth_sim_run PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_sim_run
  PUBLIC jointsynth::sim::search jointsynth::bridge::render
  PRIVATE jointsynth_warnings nlohmann_json::nlohmann_json)
