# Thin command-line tools: the `jointsynth` executable and its subcommands (tools/<name>_command.cc).
add_executable(jointsynth
  jointsynth.cc
)
target_include_directories(jointsynth PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth PRIVATE jointsynth::sim jointsynth_warnings)
target_compile_definitions(jointsynth PRIVATE JOINTSYNTH_VERSION="${PROJECT_VERSION}")
