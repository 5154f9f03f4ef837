// jointsynth reformat IN OUT --axes SPEC [--labels] [--force]
// Permutes and flips a volume's index axes (voxel/imaging/reformat.h), keeping every voxel's world position.
// Exit codes: 0 ok, 1 bad input (one line on stderr), 2 bad usage.
#include <cstdio>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "tools/cli_util.h"
#include "tools/command.h"
#include "voxel/imaging/reformat.h"
#include "voxel/imaging/volume_io.h"

namespace jointsynth::tools {
namespace {

void PrintGeometry(const char* what, const ImageGeometry& g) {
  std::printf("%s: dims %d %d %d, spacing %g %g %g mm, origin %g %g %g mm (LPS)\n", what,
              g.dims.x(), g.dims.y(), g.dims.z(), g.spacing_mm.x(), g.spacing_mm.y(),
              g.spacing_mm.z(), g.origin_mm.x(), g.origin_mm.y(), g.origin_mm.z());
  for (int a = 0; a < 3; ++a) {
    std::printf("  %c axis direction (LPS): %+.4f %+.4f %+.4f\n", "ijk"[a], g.direction(0, a) + 0.0,
                g.direction(1, a) + 0.0, g.direction(2, a) + 0.0);
  }
}

template <class ImageT, class Reader, class Writer>
int Run(const std::string& in, const std::string& out, const std::string& axes_text, Reader read,
        Writer write) {
  Expected<ImageT> image = read(in);
  if (!image.ok()) return ReportError(image.error());
  AxesSpec axes;
  if (axes_text == "lps") {
    axes = AxesTowardsLps(image->geometry);
  } else {
    Expected<AxesSpec> parsed = ParseAxesSpec(axes_text);
    if (!parsed.ok()) return ReportError(parsed.error());
    axes = *parsed;
  }
  const ImageT result = ReformatImage(*image, axes);
  if (Expected<bool> w = write(result, out); !w.ok()) return ReportError(w.error());
  std::printf("axes: %s\n", axes.ToString().c_str());
  PrintGeometry("input ", image->geometry);
  PrintGeometry("output", result.geometry);
  return kExitOk;
}

}  // namespace

int ReformatMain(int argc, char** argv) {
  CLI::App app{"Permute and flip a volume's index axes (fixed 90-degree rotations and mirrorings),\n"
               "updating spacing, origin and direction so that every voxel keeps its world position.\n"
               "No value is interpolated. Reads NIfTI, NRRD, MetaImage or a DICOM folder; writes\n"
               ".nii(.gz), .nrrd or .mha.",
               "jointsynth reformat"};
  std::string in, out, axes;
  bool labels = false, force = false;
  app.add_option("IN", in, "input volume (file, or a folder holding one DICOM series)")->required();
  app.add_option("OUT", out, "output volume (.nii, .nii.gz, .nrrd, .mha; not .seg.nrrd, whose segment keys would be lost)")->required();
  app.add_option("--axes", axes,
                 "new i,j,k axes as old axes, e.g. x,-z,y (new j = old z reversed); or 'lps' to "
                 "align i, j, k with Left, Posterior, Superior (sagittal plane = j-k)")
      ->required();
  app.add_flag("--labels", labels, "treat the volume as a label map (integers 0..65535, written as uint16)");
  app.add_flag("--force", force, "overwrite OUT if it exists");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParse(app, e);
  }
  if (Expected<bool> ok = RefuseSegmentationVolume(in, out, labels); !ok) return ReportError(ok.error());
  if (std::optional<Error> there = RefuseExistingOutput(out, force)) return ReportError(*there);
  if (labels) return Run<LabelImage>(in, out, axes, ReadLabelImage, WriteLabelImage);
  return Run<ScalarImage>(in, out, axes, ReadScalarImage, WriteScalarImage);
}

}  // namespace jointsynth::tools
