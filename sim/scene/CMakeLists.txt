# jointsynth::sim::scene — poses, scene specs, strict scene files, loaded scenes (bodies from shapes, meshes, labels).
add_library(jointsynth_sim_scene
  congruence_bodies.cc
  joint_scene.cc
  pose.cc
  scene.cc
  scene_file.cc
  scene_spec.cc
)
add_library(jointsynth::sim::scene ALIAS jointsynth_sim_scene)
target_include_directories(jointsynth_sim_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_sim_scene
  PUBLIC jointsynth::voxel::geometry jointsynth::voxel::imaging jointsynth::voxel::contact
  PRIVATE jointsynth_warnings tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
target_compile_definitions(jointsynth_sim_scene PUBLIC JOINTSYNTH_VERSION="${PROJECT_VERSION}")
