# libFuzzer targets (JOINTSYNTH_FUZZ=ON, clang): one per reader of untrusted input. Each links only the
# library that holds its reader; `fuzz_all` builds all of them (and only what they need).
# run_fuzzers.sh BUILD_DIR runs each for a fixed number of runs on its seed corpus (corpus/<target>/).
add_custom_target(fuzz_all)
function(jointsynth_add_fuzzer target source)
  cmake_parse_arguments(ARG "" "" "LIBS;DEFINES" ${ARGN})
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} jointsynth_warnings)
  target_compile_definitions(${target} PRIVATE ${ARG_DEFINES})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_all ${target})
endfunction()

jointsynth_add_fuzzer(fuzz_scene scene_fuzzer.cc LIBS jointsynth::sim::scene)
foreach(format IN ITEMS Stl Obj Ply Vtk Vtp)  # MeshFormat::k<format>; STL binary and ASCII share one
  string(TOLOWER "${format}" lower)
  jointsynth_add_fuzzer(fuzz_mesh_${lower} mesh_fuzzer.cc LIBS jointsynth::voxel::geometry
                        DEFINES JOINTSYNTH_FUZZ_MESH_FORMAT=k${format})
endforeach()
jointsynth_add_fuzzer(fuzz_seg_script seg_script_fuzzer.cc LIBS jointsynth::voxel::segmentation)
jointsynth_add_fuzzer(fuzz_state state_fuzzer.cc LIBS jointsynth::sim::run)
jointsynth_add_fuzzer(fuzz_kinematics kinematics_fuzzer.cc LIBS jointsynth::sim::invivo)
jointsynth_add_fuzzer(fuzz_run_folder run_folder_fuzzer.cc LIBS jointsynth::sim::run jointsynth::sim::rom)
jointsynth_add_fuzzer(fuzz_studio_request studio_request_fuzzer.cc LIBS jointsynth::voxel::segmentation)
