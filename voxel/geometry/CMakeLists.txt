# jointsynth::voxel::geometry — synthetic shapes, triangle meshes and their IO, voxelisation, marching cubes.
add_library(jointsynth_voxel_geometry
  marching_cubes.cc
  mesh_clean.cc
  mesh_io.cc
  mesh_io_common.cc
  mesh_io_obj.cc
  mesh_io_ply.cc
  mesh_io_stl.cc
  mesh_io_vtk.cc
  mesh_io_vtp.cc
  mesh_voxelize.cc
  shapes.cc
  surface_io.cc
)
add_library(jointsynth::voxel::geometry ALIAS jointsynth_voxel_geometry)
target_include_directories(jointsynth_voxel_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_voxel_geometry
  PUBLIC jointsynth::voxel::base
  PRIVATE jointsynth_warnings)
