# Thin command-line tools: the `jointsynth` executable and its subcommands (tools/<name>_command.cc).
add_executable(jointsynth
  jointsynth.cc
  cli_util.cc
  phantom_command.cc
  reformat_command.cc
  resample_command.cc
  scene_command.cc
)
target_include_directories(jointsynth PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth PRIVATE jointsynth::sim jointsynth_warnings CLI11::CLI11)
target_compile_definitions(jointsynth PRIVATE JOINTSYNTH_VERSION="${PROJECT_VERSION}")
