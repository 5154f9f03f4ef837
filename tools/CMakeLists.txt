# Thin command-line tools: the `jointsynth` executable and its subcommands (tools/<name>_command.cc).
add_executable(jointsynth
  jointsynth.cc
  bench_command.cc
  export_command.cc
  plot_command.cc
  render_command.cc
  segment_command.cc
  slice_command.cc
  studio_command.cc
  phantom_command.cc
  phantom_joint_command.cc
  reformat_command.cc
  resample_command.cc
  cli_util.cc
  contact_command.cc
  simulate_command.cc
  rom_command.cc
  validate_command.cc
  compare_command.cc
  scene_command.cc
  joint_scene_command.cc
  voxelize_command.cc
  invivo_command.cc
)
target_include_directories(jointsynth PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(jointsynth PRIVATE JOINTSYNTH_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
target_link_libraries(jointsynth PRIVATE jointsynth::sim jointsynth_warnings CLI11::CLI11 nlohmann_json::nlohmann_json)
# The front ends keep ASan; UBSan checks the libraries they call (JOINTSYNTH_SANITIZE_SCOPE).
target_compile_options(jointsynth PRIVATE ${jointsynth_front_end_options})
# CLI11 and nlohmann/json are most of a command file's parse time: precompiled once for all of them.
option(JOINTSYNTH_TOOLS_PCH "Precompile CLI11, nlohmann/json and common headers for tools/" ON)
if(JOINTSYNTH_TOOLS_PCH)
  target_precompile_headers(jointsynth PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp> <Eigen/Core> <Eigen/Geometry>
    <filesystem> <string> <vector>)
endif()
# The segmentation studio (docs/method.md#modelling): its HTTP layer (cpp-httplib) and the page, embedded at build
# time, as a library so that tests can run the server in-process.
pkg_check_modules(HTTPLIB QUIET IMPORTED_TARGET GLOBAL cpp-httplib)
jointsynth_require(HTTPLIB_FOUND libcpp-httplib-dev)
set(jointsynth_studio_web index.html studio.js studio.css)
list(TRANSFORM jointsynth_studio_web PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/studio/web/" OUTPUT_VARIABLE jointsynth_studio_files)
list(TRANSFORM jointsynth_studio_web PREPEND "/" OUTPUT_VARIABLE jointsynth_studio_names)
list(JOIN jointsynth_studio_files "|" jointsynth_studio_files_arg)
list(JOIN jointsynth_studio_names "|" jointsynth_studio_names_arg)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/studio_assets.cc
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/studio_assets.cc "-DFILES=${jointsynth_studio_files_arg}"
          "-DNAMES=${jointsynth_studio_names_arg}" -P ${CMAKE_CURRENT_SOURCE_DIR}/studio/embed_assets.cmake
  DEPENDS ${jointsynth_studio_files} ${CMAKE_CURRENT_SOURCE_DIR}/studio/embed_assets.cmake
  COMMENT "Embedding the studio page"
  VERBATIM)
add_library(jointsynth_studio STATIC studio/studio_server.cc ${CMAKE_CURRENT_BINARY_DIR}/studio_assets.cc)
target_include_directories(jointsynth_studio PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_studio PUBLIC jointsynth::voxel::segmentation PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json jointsynth_warnings)
target_link_libraries(jointsynth PRIVATE jointsynth_studio)
# The Python module (cmake/PythonModule.cmake decides whether it is built).
if(JOINTSYNTH_PYTHON)
  add_subdirectory(python)
endif()
