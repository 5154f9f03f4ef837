// jointsynth resample IN OUT [--voxel-mm H] [--labels] [--force]
// Resamples a volume to cubic voxels (voxel/imaging/resample.h): trilinear for scalar images, nearest
// neighbour for label maps. Exit codes: 0 ok, 1 bad input (one line on stderr), 2 bad usage.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "tools/cli_util.h"
#include "tools/command.h"
#include "voxel/support/format.h"
#include "voxel/imaging/resample.h"
#include "voxel/imaging/volume_io.h"

namespace jointsynth::tools {
namespace {

template <class ImageT, class Reader, class Writer>
int Run(const std::string& in, const std::string& out, double voxel_mm, Reader read, Writer write) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  Expected<ImageT> image = read(in);
  if (!image.ok()) return ReportError(image.error());
  const auto t1 = Clock::now();
  ResampleOptions options;
  options.voxel_mm = voxel_mm;
  Expected<ImageT> result = ResampleToCubic(*image, options);
  if (!result.ok()) {
    Error e = result.error();
    e.field = "--voxel-mm";
    return ReportError(e);
  }
  const auto t2 = Clock::now();
  if (Expected<bool> w = write(*result, out); !w.ok()) return ReportError(w.error());
  const auto t3 = Clock::now();
  const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  const ImageGeometry& a = image->geometry;
  const ImageGeometry& b = result->geometry;
  std::printf("input : dims %d %d %d, spacing %g %g %g mm, field of view %g %g %g mm\n", a.dims.x(),
              a.dims.y(), a.dims.z(), a.spacing_mm.x(), a.spacing_mm.y(), a.spacing_mm.z(),
              a.dims.x() * a.spacing_mm.x(), a.dims.y() * a.spacing_mm.y(), a.dims.z() * a.spacing_mm.z());
  std::printf("output: dims %d %d %d, voxel %g mm, field of view %g %g %g mm (%s)\n", b.dims.x(),
              b.dims.y(), b.dims.z(), b.spacing_mm.x(), b.dims.x() * b.spacing_mm.x(),
              b.dims.y() * b.spacing_mm.y(), b.dims.z() * b.spacing_mm.z(),
              std::is_same_v<ImageT, LabelImage> ? "nearest neighbour" : "trilinear");
  Note("read %.0f ms, resample %.0f ms, write %.0f ms\n", ms(t0, t1), ms(t1, t2), ms(t2, t3));
  return kExitOk;
}

}  // namespace

int ResampleMain(int argc, char** argv) {
  CLI::App app{"Resample a volume to cubic voxels, keeping the centre and (to within half a voxel per\n"
               "side) the extent of the field of view: new dims = round(dims * spacing / h).\n"
               "Trilinear interpolation for scalar images, nearest neighbour for label maps.",
               "jointsynth resample"};
  std::string in, out;
  double voxel_mm = 0;
  bool labels = false, force = false;
  app.add_option("IN", in, "input volume (file, or a folder holding one DICOM series)")->required();
  app.add_option("OUT", out, "output volume (.nii, .nii.gz, .nrrd, .mha; not .seg.nrrd, whose segment keys would be lost)")->required();
  app.add_option("--voxel-mm", voxel_mm, "cubic voxel edge h in mm (default: the smallest input spacing)")
      ->check(Checked(RealRule(0, 1e3, "mm", true)));
  app.add_flag("--labels", labels, "treat the volume as a label map: nearest neighbour, uint16 output");
  app.add_flag("--force", force, "overwrite OUT if it exists");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParse(app, e);
  }
  if (Expected<bool> ok = RefuseSegmentationVolume(in, out, labels); !ok) return ReportError(ok.error());
  if (std::optional<Error> there = RefuseExistingOutput(out, force)) return ReportError(*there);
  if (labels) return Run<LabelImage>(in, out, voxel_mm, ReadLabelImage, WriteLabelImage);
  return Run<ScalarImage>(in, out, voxel_mm, ReadScalarImage, WriteScalarImage);
}

}  // namespace jointsynth::tools
