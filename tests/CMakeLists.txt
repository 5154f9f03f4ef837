include(GoogleTest)
# The warning guard (tests/support/warning_guard.h): an object library, so that its self-registering
# listener is linked into every gtest binary even though nothing references it.
add_library(jointsynth_test_warning_guard OBJECT support/warning_guard.cc)
target_include_directories(jointsynth_test_warning_guard PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_test_warning_guard PUBLIC jointsynth::voxel::base GTest::gtest PRIVATE jointsynth_warnings)
target_compile_options(jointsynth_test_warning_guard PRIVATE ${jointsynth_front_end_options})
# A precompiled header per test binary: GoogleTest, Eigen and the standard headers most test files
# include are about a third of a test file's parse time (gtest + Eigen alone: 3.8 s of CPU per file).
# GCC 12 at -O3 reported a false -Warray-bounds inside std::string for `std::string(MACRO) + "..."`
# in three test files once the header was precompiled (an error under -Werror); they build their paths
# with std::filesystem::path instead.
option(JOINTSYNTH_TEST_PCH "Precompile GoogleTest, Eigen and common standard headers for the tests" ON)
set(jointsynth_test_pch_headers
  <gtest/gtest.h> <Eigen/Core> <Eigen/Geometry>
  <algorithm> <cmath> <cstdint> <cstdio> <cstdlib> <filesystem> <fstream> <map> <random> <set>
  <sstream> <string> <vector>)
# JOINTSYNTH_DATA points the `real` tests at ../shared/data; they skip cleanly without it.
function(jointsynth_add_gtest target)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS;ENV" ${ARGN})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} jointsynth_test_warning_guard GTest::gtest_main jointsynth_warnings)
  # ASan stays (one __SANITIZE_ADDRESS__ for all files); UBSan checks the libraries under test.
  target_compile_options(${target} PRIVATE ${jointsynth_front_end_options})
  if(JOINTSYNTH_TEST_PCH)
    target_precompile_headers(${target} PRIVATE ${jointsynth_test_pch_headers})
  endif()
  target_compile_definitions(${target} PRIVATE
    JOINTSYNTH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    JOINTSYNTH_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # ctest labels by suite name (STYLE: long tests live in `Validate…`/`Real…` suites): suites starting
  # with Validate get `validate`, Real get `real`, all others LABELS (default `unit`). The three
  # filters partition the tests; `*/Validate*` catches parameterised suites (Prefix/ValidateX.Test/0).
  set(default_labels "${ARG_LABELS}")
  if(NOT default_labels)
    set(default_labels unit)
  endif()
  set(validate_filter "Validate*:*/Validate*")
  set(real_filter "Real*:*/Real*")
  # ENV: one ENVIRONMENT_MODIFICATION entry (VAR=op:value) for this binary's tests.
  set(extra_properties "")
  if(ARG_ENV)
    set(extra_properties ENVIRONMENT_MODIFICATION "${ARG_ENV}")
  endif()
  foreach(group IN ITEMS validate real default)
    if(group STREQUAL "validate")
      set(filter "${validate_filter}")
      set(labels validate)
    elseif(group STREQUAL "real")
      set(filter "${real_filter}")
      set(labels real)
    else()
      set(filter "-${validate_filter}:${real_filter}")
      set(labels "${default_labels}")
    endif()
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 TEST_FILTER "${filter}"
      PROPERTIES LABELS "${labels}" ENVIRONMENT "JOINTSYNTH_SOURCE_DIR=${PROJECT_SOURCE_DIR}" ${extra_properties})
  endforeach()
endfunction()

# The test binaries that render with OSMesa (bridge_render_tests, sim_run_tests, cli_tests) run without
# LeakSanitizer's leak check under the sanitizers: its tracer crashed ("Tracer caught signal 11", while
# it suspends the process's threads at exit, llvmpipe's among them) in one or two of their tests after
# they had passed, which tests moving with the code's layout (a renderer test, then a CLI test that
# runs `render`); the same tests passed outside ctest and with detect_leaks=0, and LP_NUM_THREADS=0,
# use_tls=0, use_stacks=0 or an earlier check did not help. The crash is in the sanitizer; ASan's
# memory-error checks still run there, and every other binary keeps the leak check.
set(jointsynth_render_test_environment "")
if(JOINTSYNTH_SANITIZE)
  set(jointsynth_render_test_environment "ASAN_OPTIONS=set:detect_leaks=0:abort_on_error=1")
endif()

add_subdirectory(voxel)
add_subdirectory(sim)
add_subdirectory(bridge)
add_subdirectory(tools)
add_subdirectory(cluster)
if(JOINTSYNTH_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
# The scripted synthetic validation (docs/method.md#synthetic-cases) through the CLI; ~5 s.
add_test(NAME validate_synthetic COMMAND jointsynth validate --out ${PROJECT_BINARY_DIR}/validate_out --force)
set_tests_properties(validate_synthetic PROPERTIES LABELS validate)
# The screw-joint phantoms: the robust method must recover all six
# known axes within 3 degrees (exit 1 otherwise); ~45 s on 2 cores, run alone so it has both.
add_test(NAME validate_phantoms
         COMMAND jointsynth validate --phantoms --out ${PROJECT_BINARY_DIR}/validate_phantoms_out --threads 2 --force)
set_tests_properties(validate_phantoms PROPERTIES LABELS validate RUN_SERIAL TRUE TIMEOUT 1200)
# The warning guard fails a test that raises an undeclared warning (tests/support/warning_guard.h).
add_test(NAME warning_guard_fails_undeclared
         COMMAND voxel_base_tests --gtest_filter=WarningGuardSelfTest.RaisesUndeclared)
set_tests_properties(warning_guard_fails_undeclared PROPERTIES LABELS unit
                     PASS_REGULAR_EXPRESSION "unexpected warning trust_region[^\n]*raised 1 times.*FAILED  \\] WarningGuardSelfTest.RaisesUndeclared"
                     ENVIRONMENT "JOINTSYNTH_WARNING_GUARD_SELF_TEST=1")
# The layout contract: every file keeps to its room's README (uses rooms, may use), and the checker
# itself catches planted violations.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME layout COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_layout.py ${PROJECT_SOURCE_DIR})
add_test(NAME layout_self_test COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_layout.py --self-test)
set_tests_properties(layout layout_self_test PROPERTIES LABELS unit)
# No function over 100 lines outside tests/ (tests/layout/function_length.py), and the checker itself
# catches planted long functions.
add_test(NAME function_length
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/layout/function_length.py ${PROJECT_SOURCE_DIR})
add_test(NAME function_length_self_test
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/layout/function_length.py --self-test)
set_tests_properties(function_length function_length_self_test PROPERTIES LABELS unit)
# The hostile-input campaign (tests/hostile/campaign.py): one case a line, each a command,
# its expected exit code and message, and the outputs that must not be left; prints a table
# category x verdict. Label `hostile` (a few minutes: it simulates a default-method run with its report).
add_test(NAME hostile_campaign
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/hostile/campaign.py $<TARGET_FILE:jointsynth>
                 ${PROJECT_SOURCE_DIR}/scenes)
set_tests_properties(hostile_campaign PROPERTIES LABELS hostile TIMEOUT 1800)
# Every writing command on a full disk (tests/hostile/full_disk.py): a tmpfs filled to k bytes free
# for k from 0 to the command's output size; each run succeeds or exits 1 naming a file, and leaves
# no partial file. One test per command; skipped (77) where neither a tmpfs nor ulimit -f works.
foreach(command IN ITEMS simulate exhaustive rom invivo compare plot render export joint-scene phantom
                         phantom-joint resample reformat voxelize segment slice validate)
  add_test(NAME full_disk_${command}
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/hostile/full_disk.py $<TARGET_FILE:jointsynth>
                   ${PROJECT_SOURCE_DIR}/scenes ${command})
  set_tests_properties(full_disk_${command} PROPERTIES LABELS hostile TIMEOUT 900 SKIP_RETURN_CODE 77)
endforeach()
# A range-of-motion map's I/O is linear in its nodes: 1,000 nodes write at most 15x the bytes of 100
# (tests/hostile/rom_io.py, bytes counted by the kernel).
add_test(NAME rom_io_linear
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/hostile/rom_io.py $<TARGET_FILE:jointsynth>)
set_tests_properties(rom_io_linear PROPERTIES LABELS hostile TIMEOUT 900)
# The workflow's manifest and config checks (tools/workflow/scripts/manifest.py), and a mutation
# fuzzer of the manifest reader (Python: out of libFuzzer's reach), a fixed number of inputs.
add_test(NAME workflow_manifest COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/tools/workflow/manifest_test.py)
add_test(NAME fuzz_manifest COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/manifest_fuzz.py 20000)
set_tests_properties(workflow_manifest fuzz_manifest PROPERTIES LABELS unit)
# The documentation (docs/, mkdocs.yml, every Markdown file): `mkdocs build --strict` (skipped without
# mkdocs, exit 77, except under CI=true, where it fails), and every relative link and anchor checked
# (tests/docs/check_links.py; MkDocs checks no anchors), with the checker's self-test.
add_test(NAME docs_build COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs/build_docs.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(docs_build PROPERTIES LABELS unit SKIP_RETURN_CODE 77)
add_test(NAME docs_links COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_links.py ${PROJECT_SOURCE_DIR})
add_test(NAME docs_links_self_test COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_links.py --self-test)
set_tests_properties(docs_links docs_links_self_test PROPERTIES LABELS unit)
# The pytest suites, the install and the package tests (tests/python.cmake).
include(python.cmake)
