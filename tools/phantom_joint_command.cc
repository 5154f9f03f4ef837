// jointsynth phantom-joint --kind barrel|torus --inclination-deg A --deviation-deg B [--voxel-mm h]
//     [--lattice-rotation-deg r] [--seed N] --out DIR [--force]
// Writes a screw-joint phantom with a known axis (sim/validation/screw_phantom.h): DIR/labels.nii.gz,
// DIR/scene.toml (a roll-step simulation) and DIR/truth.json (the axis and the true pose of every
// step). Exit codes: 0 ok, 1 bad input, 2 usage.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "sim/validation/screw_phantom.h"
#include "tools/cli_util.h"
#include "tools/command.h"

namespace jointsynth::tools {

int PhantomJointMain(int argc, char** argv) {
  CLI::App app{"Write a screw-joint phantom with a known axis (sim/screw_phantom.h): a static block whose\n"
               "groove is a surface of revolution about the axis a = (cos A sin B, sin A, cos A cos B)\n"
               "(world: +y superior, +z anterior, +x medial) and the matching moving body seated in it\n"
               "with a gap of at least half a voxel, both voxelised on one lattice. Writes DIR/labels.nii.gz\n"
               "(1 static, 2 moving), DIR/scene.toml (roll stepped -10..10 by 2.5 degrees) and\n"
               "DIR/truth.json (the axis and the true pose of every step).",
               "jointsynth phantom-joint"};
  ScrewPhantomOptions options;
  std::string out;
  bool force = false;
  std::string kind = "barrel";
  app.add_option("--kind", kind,
                 "barrel (groove radius 6 - k s^2 mm, 5 mm at the ends, 16 mm long, closed at its lower end) "
                 "or torus (a tube of radius 4 mm about a ring of radius 12 mm; the moving body is a "
                 "120-degree arc of it); default barrel")
      ->check(CLI::IsMember({"barrel", "torus"}));
  app.add_option("--inclination-deg", options.inclination_deg,
                 "A: the axis's inclination above the horizontal plane, degrees, in [10, 80]")
      ->required()->check(Checked(RealRule(10, 80, "degrees")));
  app.add_option("--deviation-deg", options.deviation_deg,
                 "B: the axis's deviation from +z (anterior) towards +x (medial), degrees, in [-80, 80]")
      ->required()->check(Checked(RealRule(-80, 80, "degrees")));
  app.add_option("--voxel-mm", options.voxel_mm, "voxel edge h, mm (default 0.5); the joint's size is in mm")
      ->check(Checked(RealRule(0, 1e3, "mm", true)));
  app.add_option("--lattice-rotation-deg", options.lattice_rotation_deg,
                 "rotate the lattice by this angle about the world direction (1,1,1)/sqrt(3), degrees "
                 "(default 0); changes the voxels, not the truth")
      ->check(Checked(RealRule(-360, 360, "degrees")));
  long long seed = 0;
  app.add_option("--seed", seed,
                 "integer >= 0: sub-voxel offset of the lattice origin (default 0: none); each seed is a different "
                 "voxelisation of the same joint")
      ->check(Checked(CountRule(kMaxSeed, false, "a seed")));
  app.add_option("--out", out, "output folder (created if needed)")->required();
  app.add_flag("--force", force, "overwrite existing outputs");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParse(app, e);
  }

  options.seed = static_cast<uint64_t>(seed);
  options.kind = kind == "torus" ? ScrewKind::kTorus : ScrewKind::kBarrel;
  Expected<ScrewPhantom> phantom = MakeScrewPhantom(options);
  if (!phantom.ok()) return ReportError(phantom.error());
  if (Expected<bool> w = WriteScrewPhantom(*phantom, out, force); !w.ok()) return ReportError(w.error());
  const ScrewPhantom& p = *phantom;
  const Eigen::Vector3i& d = p.labels.geometry.dims;
  std::printf("phantom-joint: %s, inclination %g deg, deviation %g deg, h %g mm, lattice rotation %g deg, seed %llu\n",
              ScrewKindName(options.kind), options.inclination_deg, options.deviation_deg, options.voxel_mm,
              options.lattice_rotation_deg, static_cast<unsigned long long>(options.seed));
  std::printf("  labels %d x %d x %d: %lld static voxels, %lld moving voxels; gap %.4g mm, V0 %.4g mm3\n", d.x(),
              d.y(), d.z(), static_cast<long long>(p.static_voxels), static_cast<long long>(p.moving_voxels), p.gap_mm,
              p.v0_mm3);
  std::printf("  axis (%.6f, %.6f, %.6f) through (%g, %g, %g) mm -> %s/{labels.nii.gz, scene.toml, truth.json}\n",
              p.axis_direction_W.x(), p.axis_direction_W.y(), p.axis_direction_W.z(), p.axis_point_W_mm.x(),
              p.axis_point_W_mm.y(), p.axis_point_W_mm.z(), out.c_str());
  return kExitOk;
}

}  // namespace jointsynth::tools
