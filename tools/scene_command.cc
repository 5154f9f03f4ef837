// jointsynth scene SCENE [--print] [--json] [--data DIR]
// Checks a scene file (docs/scenes.md) and echoes it fully resolved: every key with its default, file
// units (mm, degrees), absolute paths. Exit codes: 0 ok, 1 a bad scene (one line on stderr), 2 bad usage.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "sim/scene/scene_file.h"
#include "sim/search/method.h"
#include "tools/cli_util.h"
#include "tools/command.h"

namespace jointsynth::tools {

int SceneMain(int argc, char** argv) {
  CLI::App app{"Check a scene file and print it fully resolved: every key, defaults included, in the\n"
               "file's units (mm, degrees), with absolute paths. scenes/README.md describes every key.",
               "jointsynth scene"};
  std::string scene_file, data_dir;
  bool print = false, json = false;
  app.add_option("SCENE", scene_file, "scene file (TOML)")->required();
  app.add_flag("--print", print,
               "print the resolved scene as TOML on stdout (it reads back to the same scene), then the resolved "
               "method as comments");
  app.add_flag("--json", json, "print the resolved scene as one JSON object on stdout instead");
  app.add_option("--data", data_dir,
                 "what ${JOINTSYNTH_DATA} expands to in the scene's paths (default: the environment "
                 "variable JOINTSYNTH_DATA)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParse(app, e);
  }

  SceneLoadOptions options;
  if (!data_dir.empty()) options.data_dir = data_dir;
  const Expected<SceneSpec> scene = LoadSceneFile(scene_file, options);
  if (!scene.ok()) return ReportError(scene.error());
  if (json) std::fputs(SceneToJson(*scene).c_str(), stdout);
  else if (print) std::fputs((PrintSceneToml(*scene) + "\n" + MethodTomlComment(ResolveMethod(*scene))).c_str(), stdout);
  else std::printf("%s: ok\n", scene_file.c_str());
  return kExitOk;
}

}  // namespace jointsynth::tools
