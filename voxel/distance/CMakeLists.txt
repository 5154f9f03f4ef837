# jointsynth::voxel::distance — exact closest points over a triangle BVH, the closed-mesh check, the fixed body's signed distance field.
jointsynth_add_room(
  SOURCES
    closed_mesh.cc
    signed_distance_field.cc
    signed_distance_field_build.cc
    triangle_bvh.cc
  PUBLIC jointsynth::voxel::geometry)
