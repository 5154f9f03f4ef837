# Google Benchmark targets (docs/performance.md). Each runs once under ctest as a smoke test (label `bench`), so
# they don't rot; run the binaries directly for figures.
function(jointsynth_add_benchmark target)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;SMOKE_ARGS" ${ARGN})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} benchmark::benchmark jointsynth_warnings)
  add_test(NAME ${target} COMMAND ${target} --benchmark_min_time=0.01 ${ARG_SMOKE_ARGS})
  set_tests_properties(${target} PROPERTIES LABELS bench)
endfunction()

jointsynth_add_benchmark(contact_bench SOURCES contact_bench.cc LIBS jointsynth::voxel::contact)
jointsynth_add_benchmark(cull_bench SOURCES cull_bench.cc LIBS jointsynth::bridge::collision jointsynth::voxel::contact)
jointsynth_add_benchmark(distance_bench SOURCES distance_bench.cc LIBS jointsynth::voxel::distance)
jointsynth_add_benchmark(voxelize_bench SOURCES voxelize_bench.cc LIBS jointsynth::voxel::geometry)
jointsynth_add_benchmark(segmentation_bench SOURCES segmentation_bench.cc LIBS jointsynth::voxel::segmentation)
jointsynth_add_benchmark(sim_bench SOURCES sim_bench.cc LIBS jointsynth::sim::search)
target_compile_definitions(sim_bench PRIVATE JOINTSYNTH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The smoke run serves 512-px slices (the 4096-px batches take tens of seconds on 2 cores).
jointsynth_add_benchmark(studio_bench SOURCES studio_bench.cc LIBS jointsynth_studio PkgConfig::HTTPLIB jointsynth::voxel::imaging
                         SMOKE_ARGS --benchmark_filter=width:512)
