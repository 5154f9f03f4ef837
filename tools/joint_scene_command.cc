// jointsynth joint-scene --fixed CALC --moving TALUS --side right|left --out scene.toml [...]
// A complete subtalar scene from two bones (sim/scene/joint_scene.h; V0 by sim/search/press_v0.h).
// Exit codes: 0 written, 1 bad input (one line on stderr), 2 bad usage.
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "sim/scene/joint_scene.h"
#include "sim/search/press_v0.h"
#include "tools/cli_util.h"
#include "tools/command.h"
#include "voxel/support/atomic_file.h"

namespace jointsynth::tools {
namespace {

int Fail(const std::string& flag, const std::string& message) {
  return ReportError(Error{"", 0, flag, message});
}

/// "x,y,z" → a vector, or nullopt.
std::optional<Eigen::Vector3d> ParseVector(const std::string& text) {
  Eigen::Vector3d v;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &v.x(), &v.y(), &v.z(), &tail) != 3) return std::nullopt;
  return v;
}

/// What joint-scene prints after writing the scene: the anatomical axes and the load (or V0).
void PrintWritten(const std::string& out, const JointScene& scene, const JointSceneOptions& o) {
  const AnatomicalFrame& a = scene.spec.anatomy;
  std::printf("wrote %s\n  anterior (%.4f, %.4f, %.4f)  medial (%.4f, %.4f, %.4f)\n", out.c_str(), a.anterior_W.x(),
              a.anterior_W.y(), a.anterior_W.z(), a.medial_W.x(), a.medial_W.y(), a.medial_W.z());
  if (scene.spec.motion.criterion == Criterion::kCongruence) {
    const Eigen::Vector3d& d = scene.load_direction_W;
    std::printf("  load along the facets' normal (%.4f, %.4f, %.4f), over %.0f mm2 of the moving bone\n", d.x(), d.y(),
                d.z(), scene.facet_area_mm2);
  } else {
    std::printf("  first overlap d0 = %.3f mm, V0 = %g mm3 (overlap at d0 + %g mm)\n", scene.press.first_overlap_mm,
                scene.spec.contact_volume.v0_mm3, o.press_past_contact_mm);
  }
}

}  // namespace

int JointSceneMain(int argc, char** argv) {
  CLI::App app{"Write a complete subtalar scene from two bones, with nothing typed by hand: [frame] and\n"
               "[anatomy] from the bones' principal axes, the stepped DOF (default yaw, -12..12 deg by 1),\n"
               "and the criterion: congruence (default; an elastic cartilage layer at a body-weight load\n"
               "along the facets' mean normal, resolved and written as a comment) or hamilton (f = A/D with\n"
               "V0 by the press rule: first overlap d0 pressing straight down from the scanned pose;\n"
               "V0 = the overlap at d0 + 1 mm, measured with the method's own volume model). Each derived\n"
               "value is commented with how it was obtained. Rules: scenes/real/README.md.",
               "jointsynth joint-scene"};
  std::string fixed_text, moving_text, side, superior_text = "0,0,1", step = "yaw", frame = "scanner";
  std::string method = "robust", criterion, out, data_dir, fixed_name = "calcaneus", moving_name = "talus";
  std::optional<double> from, to, by;
  double voxel_mm = 0.5;
  bool force = false;
  app.add_option("--fixed", fixed_text, "the fixed bone (calcaneus): a mesh (.stl .obj .ply .vtk .vtp) or FILE.nii.gz:LABEL[,LABEL]")->required();
  app.add_option("--moving", moving_text, "the moving bone (talus), the same way")->required();
  app.add_option("--side", side, "right or left: which foot (medial = superior x anterior for right, anterior x superior for left)")->required();
  app.add_option("--superior", superior_text, "the superior direction x,y,z in the bones' frame (default 0,0,1: the scanner's +z, LPS)");
  app.add_option("--step", step, "the stepped DOF: yaw (default; inversion/eversion), roll, pitch, horizontal or depth");
  app.add_option("--from", from, "first step (degrees, or mm for a translation; default -12)")
      ->check(Checked(RealRule(-1e3, 1e3, "degrees or mm")));
  app.add_option("--to", to, "last step (default 12)")->check(Checked(RealRule(-1e3, 1e3, "degrees or mm")));
  app.add_option("--by", by, "step size (default 1)")->check(Checked(RealRule(-1e3, 1e3, "degrees or mm")));
  app.add_option("--voxel-mm", voxel_mm, "voxel edge h, mm (default 0.5)")->check(Checked(RealRule(0, 1e3, "mm", true)));
  app.add_option("--frame", frame,
                 "scanner (default): horizontal = the scanner axis nearest medial, so yaw turns about the scanner "
                 "axis nearest anterior (on the walking data it fits the measured rotation better, "
                 "scenes/real/README.md); anatomy: horizontal = medial, so yaw turns about the calcaneal anterior axis");
  app.add_option("--method", method, "robust (default) or thesis: the method the scene is for; V0 is measured with its volume model");
  app.add_option("--criterion", criterion,
                 "congruence (the default with the robust method: the most congruent pose of an elastic cartilage "
                 "layer at a load) or hamilton (f = A/D at the overlap volume V0; the default and the only criterion "
                 "with --method thesis)");
  app.add_option("--fixed-name", fixed_name, "the fixed body's name (default calcaneus)");
  app.add_option("--moving-name", moving_name, "the moving body's name (default talus)");
  app.add_option("--out", out, "the scene file to write")->required();
  app.add_flag("--force", force, "overwrite --out if it exists");
  app.add_option("--data", data_dir,
                 "the data folder (default: the environment variable JOINTSYNTH_DATA): bone paths under it are "
                 "written as ${JOINTSYNTH_DATA}/..., and a leading ${JOINTSYNTH_DATA} in --fixed/--moving expands to it");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParse(app, e);
  }

  JointSceneOptions o;
  if (!data_dir.empty()) o.data_dir = std::filesystem::path(data_dir);
  else if (const char* env = std::getenv("JOINTSYNTH_DATA"); env && *env) o.data_dir = std::filesystem::path(env);
  if (side == "right") o.side = FootSide::kRight;
  else if (side == "left") o.side = FootSide::kLeft;
  else return Fail("--side", "expected right or left, got '" + side + "'");
  if (frame == "anatomy") o.frame = FrameChoice::kAnatomy;
  else if (frame == "scanner") o.frame = FrameChoice::kScanner;
  else return Fail("--frame", "expected anatomy or scanner, got '" + frame + "'");
  if (method == "robust") o.method = Method::kRobust;
  else if (method == "thesis") o.method = Method::kThesis;
  else return Fail("--method", "expected robust or thesis, got '" + method + "'");
  if (criterion.empty()) o.criterion = o.method == Method::kThesis ? Criterion::kHamilton : Criterion::kCongruence;
  else if (criterion == "congruence") o.criterion = Criterion::kCongruence;
  else if (criterion == "hamilton") o.criterion = Criterion::kHamilton;
  else return Fail("--criterion", "expected congruence or hamilton, got '" + criterion + "'");
  const std::optional<Dof> dof = ParseDofName(step);
  if (!dof) return Fail("--step", "expected yaw, roll, pitch, horizontal or depth, got '" + step + "'");
  o.step = *dof;
  const std::optional<Eigen::Vector3d> superior = ParseVector(superior_text);
  if (!superior) return Fail("--superior", "expected three comma-separated numbers x,y,z, got '" + superior_text + "'");
  o.superior = *superior;
  if (from) o.from = DofFromFileUnit(o.step, *from);
  if (to) o.to = DofFromFileUnit(o.step, *to);
  if (by) o.by = DofFromFileUnit(o.step, *by);
  o.voxel_mm = voxel_mm;
  o.fixed_name = fixed_name;
  o.moving_name = moving_name;
  o.out_name = std::filesystem::path(out).filename().string();
  Expected<BoneInput> fixed = ParseBoneArgument(fixed_text, "--fixed", o.data_dir);
  if (!fixed.ok()) return ReportError(fixed.error());
  Expected<BoneInput> moving = ParseBoneArgument(moving_text, "--moving", o.data_dir);
  if (!moving.ok()) return ReportError(moving.error());
  o.fixed = *fixed;
  o.moving = *moving;
  if (std::filesystem::exists(out) && !force)
    return Fail("--out", out + " exists; pass --force to replace it");

  const Expected<JointScene> scene = MakeJointScene(o, &MeasurePressV0);
  if (!scene.ok()) return ReportError(scene.error());
  const Expected<bool> written = WriteFileAtomic(out, scene->toml);
  if (!written.ok()) return ReportError(written.error());
  PrintWritten(out, *scene, o);
  return kExitOk;
}

}  // namespace jointsynth::tools
