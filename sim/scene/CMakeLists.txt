# jointsynth::sim::scene — poses, scene specs, strict scene files, loaded scenes (bodies from shapes, meshes, labels).
jointsynth_add_room(
  SOURCES
    congruence_bodies.cc
    joint_coordinates.cc
    joint_scene.cc
    pose.cc
    scene.cc
    scene_file_read.cc
    scene_file_write.cc
    scene_spec.cc
  PUBLIC jointsynth::voxel::geometry jointsynth::voxel::imaging jointsynth::voxel::contact
  PRIVATE jointsynth::voxel::toml nlohmann_json::nlohmann_json)
target_compile_definitions(jointsynth_sim_scene PUBLIC JOINTSYNTH_VERSION="${PROJECT_VERSION}")
