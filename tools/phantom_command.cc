// jointsynth phantom OUT [--seed N] [--labels-out L] [--large] [--force]
// Writes the scan-like phantom of voxel/imaging/scan_phantom.h: an MR-like volume of a calcaneus block with a
// concave facet and a talus with a convex one (bone dark, cartilage grey, fluid bright, a smooth bias
// field, Gaussian noise), and optionally its true label map. Exit codes: 0 ok, 1 bad input, 2 usage.
#include <cstdio>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "tools/cli_util.h"
#include "tools/command.h"
#include "voxel/imaging/scan_phantom.h"
#include "voxel/imaging/volume_io.h"

namespace jointsynth::tools {

int PhantomMain(int argc, char** argv) {
  CLI::App app{"Write a scan-like phantom of two articulating bodies (voxel/scan_phantom.h) and its true\n"
               "label map: 1 calcaneus bone, 2 calcaneus cartilage, 3 talus bone, 4 talus cartilage,\n"
               "5 joint fluid. Voxels 0.625 x 0.625 x 1.05 mm, LPS, field of view centred on the origin.\n"
               "Intensities: soft tissue 300, bone 100, cartilage 550, fluid 900, times a bias field in\n"
               "[0.9, 1.1], plus Gaussian noise of sigma 20.",
               "jointsynth phantom"};
  std::string out, labels_out;
  PhantomOptions options;
  bool large = false, force = false;
  app.add_option("OUT", out, "output volume (.nii, .nii.gz, .nrrd, .mha)")->required();
  long long seed = static_cast<long long>(options.seed);
  app.add_option("--seed", seed, "noise seed >= 0 (default 1); the volume is bit-identical per seed")
      ->check(Checked(CountRule(kMaxSeed, false, "a seed")));
  app.add_option("--labels-out", labels_out, "also write the true label map here (uint16)");
  app.add_flag("--large", large, "256 x 256 x 86 voxels instead of 128 x 128 x 48 (same spacing)");
  app.add_option("--noise-sigma", options.noise_sigma, "Gaussian noise sigma (default 20)")
      ->check(Checked(RealRule(0, 1e6, "intensity units")));
  app.add_flag("--force", force, "overwrite existing outputs");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParse(app, e);
  }
  if (large) options.dims = {256, 256, 86};
  options.seed = static_cast<uint64_t>(seed);
  std::error_code ec;
  if (!labels_out.empty() && (labels_out == out || std::filesystem::weakly_canonical(labels_out, ec) ==
                                                       std::filesystem::weakly_canonical(out, ec)))
    return ReportError(Error{labels_out, 0, "--labels-out", "is the same file as the volume OUT; give another path"});
  for (const std::string& path : {out, labels_out})
    if (std::optional<Error> there = path.empty() ? std::nullopt : RefuseExistingOutput(path, force))
      return ReportError(*there);
  Expected<ScanPhantom> phantom = MakeScanPhantom(options);
  if (!phantom.ok()) return ReportError(phantom.error());
  if (Expected<bool> w = WriteScalarImage(phantom->image, out); !w.ok()) return ReportError(w.error());
  if (!labels_out.empty()) {
    if (Expected<bool> w = WriteLabelImage(phantom->labels, labels_out); !w.ok()) {
      return ReportError(w.error());
    }
  }
  const ImageGeometry& g = phantom->image.geometry;
  std::printf("phantom: dims %d %d %d, spacing %g %g %g mm, seed %llu -> %s%s%s\n", g.dims.x(),
              g.dims.y(), g.dims.z(), g.spacing_mm.x(), g.spacing_mm.y(), g.spacing_mm.z(),
              static_cast<unsigned long long>(options.seed), out.c_str(),
              labels_out.empty() ? "" : ", labels -> ", labels_out.c_str());
  return kExitOk;
}

}  // namespace jointsynth::tools
