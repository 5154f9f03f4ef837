# jointsynth::voxel — one library per room (voxel/README.md). Dependencies go one way:
# base <- support <- geometry <- contact; geometry <- distance;  support <- imaging <- segmentation;
# support <- toml <- segmentation, sim/scene (toml++ only in toml). Eigen everywhere; ITK only in imaging.
add_subdirectory(base)
add_subdirectory(support)
add_subdirectory(toml)
add_subdirectory(geometry)
add_subdirectory(contact)
add_subdirectory(distance)
add_subdirectory(imaging)
add_subdirectory(segmentation)

# The whole folder, for the tools and for code that needs several rooms.
add_library(jointsynth_voxel INTERFACE)
add_library(jointsynth::voxel ALIAS jointsynth_voxel)
target_link_libraries(jointsynth_voxel INTERFACE jointsynth::voxel::base jointsynth::voxel::support jointsynth::voxel::toml jointsynth::voxel::geometry
                      jointsynth::voxel::contact jointsynth::voxel::distance jointsynth::voxel::imaging jointsynth::voxel::segmentation)
