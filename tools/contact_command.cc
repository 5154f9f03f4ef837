// jointsynth contact SCENE --pose x,y,z,roll,pitch,yaw [--fixed-y] [--json] [--no-cull] [--no-sweep]
// Evaluates one pose of the moving body (docs/method.md#thesis-method).
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "sim/search/contact_evaluator.h"
#include "sim/search/pose_measure_fields.h"
#include "sim/run/run_files.h"
#include "tools/cli_util.h"
#include "tools/command.h"

namespace jointsynth::tools {

int ContactMain(int argc, char** argv) {
  CLI::App app{"Evaluate one pose of the moving body: kernel overlap volume, contact area, and (unless\n"
               "--fixed-y) the V0 search's y, D and f. The pose is relative to where the scene places the\n"
               "moving body, in the scene's motion frame; mm and degrees.",
               "jointsynth contact"};
  std::string scene_file, pose_text, data_dir;
  bool fixed_y = false, json = false, no_cull = false, no_sweep = false;
  app.add_option("SCENE", scene_file, "scene file (TOML)")->required();
  app.add_option("--pose", pose_text,
                 "x,y,z,roll,pitch,yaw in mm and degrees (default: the scene's [motion] initial pose "
                 "with the stepped DOF at `from`)");
  app.add_flag("--fixed-y", fixed_y, "use the pose's y as is instead of solving y for V0");
  app.add_flag("--json", json, "print one JSON object on stdout (logs go to stderr)");
  app.add_flag("--no-cull", no_cull, "run the plain narrow phase without FCL brick culling");
  app.add_flag("--no-sweep", no_sweep,
               "robust V0 search: step through a gap instead of jumping to Bullet's first brick contact "
               "(to measure what the sweep saves; same levels to the volume tolerance)");
  app.add_option("--data", data_dir, "what ${JOINTSYNTH_DATA} expands to in the scene's paths");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParse(app, e);
  }

  SceneLoadOptions load;
  if (!data_dir.empty()) load.data_dir = data_dir;
  Expected<Scene> scene = LoadScene(scene_file, load);
  if (!scene.ok()) return ReportError(scene.error());
  PoseVector pose = scene->spec.motion.initial;
  pose[static_cast<int>(scene->spec.motion.step)] = scene->spec.motion.from;
  if (!pose_text.empty()) {
    const std::optional<PoseVector> parsed = ParsePoseArgument(pose_text);
    if (!parsed) {
      Note("--pose: expected 6 comma-separated numbers "
                           "x,y,z,roll,pitch,yaw (mm, degrees), got '%s'\n", pose_text.c_str());
      return kExitUsage;
    }
    pose = *parsed;
  }

  const ContactModel model(*scene, DefaultThreadCount());  // bitwise the same at any count
  ContactEvaluator evaluator(model, EvaluatorOptions{.cull = !no_cull, .bullet_sweep = !no_sweep});
  const PoseMeasures m = fixed_y ? evaluator.EvaluateAtFixedY(pose) : evaluator.Evaluate(pose);

  const bool solved = !fixed_y;
  const bool defined = fixed_y || m.feasible;
  if (json) {
    nlohmann::ordered_json j;
    j["scene"] = scene_file;
    nlohmann::ordered_json p = nlohmann::ordered_json::array();
    for (int d = 0; d < kNumDofs; ++d) p.push_back(DofToFileUnit(Dof(d), m.pose[d]));
    j["pose"] = p;
    j["fixed_y"] = fixed_y;
    if (solved) j["feasible"] = m.feasible;
    for (const NamedMeasure& field : PoseMeasureFields(m, solved)) {
      nlohmann::ordered_json& v = j[std::string(field.name)];
      if (!field.value) v = nullptr;
      else if (field.count) v = static_cast<int64_t>(*field.value);
      else v = *field.value;
    }
    if (solved && !m.feasible) j["reason"] = m.reason;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%-16s %s\n", "volume_mm3", defined ? FormatDouble(m.volume_mm3).c_str() : "");
    std::printf("%-16s %s\n", "area_mm2", defined ? FormatDouble(m.area_mm2).c_str() : "");
    if (solved) {
      std::printf("%-16s %s\n", "feasible", m.feasible ? "true" : "false");
      std::printf("%-16s %s\n", "y_mm", m.feasible ? FormatDouble(m.pose[1]).c_str() : "");
      std::printf("%-16s %s\n", "y_noncontact_mm", m.feasible ? FormatDouble(m.y_noncontact_mm).c_str() : "");
      std::printf("%-16s %s\n", "D_mm", m.feasible ? FormatDouble(m.D_mm).c_str() : "");
      std::printf("%-16s %s\n", "f", m.feasible ? FormatDouble(m.f).c_str() : "");
    }
  }
  if (solved && !m.feasible) {
    Note("infeasible pose: %s\n", m.reason.c_str());
    return kExitInfeasible;
  }
  return kExitOk;
}

}  // namespace jointsynth::tools
