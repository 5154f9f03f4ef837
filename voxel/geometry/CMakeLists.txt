# jointsynth::voxel::geometry — synthetic shapes, triangle meshes and their IO, voxelisation, marching cubes.
jointsynth_add_room(
  SOURCES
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
  PUBLIC jointsynth::voxel::support)
