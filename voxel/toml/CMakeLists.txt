# jointsynth::voxel::toml — the strict TOML reader that scene files and segmentation ops scripts share (one guarded parse, typed getters, unknown-key rejection), the TOML text pre-check, value checks and quoting.
jointsynth_add_room(
  SOURCES
    strict_toml.cc
    toml_precheck.cc
    toml_values.cc
  PUBLIC jointsynth::voxel::support Eigen3::Eigen tomlplusplus::tomlplusplus)
