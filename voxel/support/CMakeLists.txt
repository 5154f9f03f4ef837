# jointsynth::voxel::support — utilities on top of base: the number formatter, input-file and size limits, atomic files, hashing, huge pages, parallel loops, XML escaping.
jointsynth_add_room(
  SOURCES
    atomic_file.cc
    format.cc
    input_file.cc
    xml_escape.cc
  PUBLIC jointsynth::voxel::base Threads::Threads)
