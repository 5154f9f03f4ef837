# jointsynth::voxel::contact — the narrow phase: kernel overlap and contact area (thesis), their smooth versions (robust).
jointsynth_add_room(
  SOURCES
    contact_area.cc
    overlap_volume.cc
    smooth_contact_area.cc
    smooth_field.cc
    smooth_overlap_volume.cc
  PUBLIC jointsynth::voxel::geometry)
