include(GoogleTest)
# JOINTSYNTH_DATA points the `real` tests at ../shared/data; they skip cleanly without it.
function(jointsynth_add_gtest target)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest_main jointsynth_warnings)
  target_compile_definitions(${target} PRIVATE
    JOINTSYNTH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    JOINTSYNTH_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${ARG_LABELS}" ENVIRONMENT "JOINTSYNTH_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

add_subdirectory(voxel)
add_subdirectory(sim)
add_subdirectory(bridge)
add_subdirectory(tools)
if(JOINTSYNTH_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
