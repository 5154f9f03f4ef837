// jointsynth segment VOLUME --script ops.toml --out labels.seg.nrrd [--labels IN] [--force]
// Replays a segmentation ops script (voxel/segmentation/seg_script.h) on a volume (docs/method.md#modelling) and writes the
// label map: a .seg.nrrd with 3D Slicer's segment names and colours, or any volume format, plus an
// ITK-SNAP label description file alongside (voxel/segmentation/segmentation_io.h).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "tools/cli_util.h"
#include "tools/command.h"
#include "voxel/support/format.h"
#include "voxel/segmentation/seg_script.h"
#include "voxel/segmentation/seg_session.h"
#include "voxel/segmentation/segmentation_io.h"
#include "voxel/imaging/volume_io.h"

namespace jointsynth::tools {

int SegmentMain(int argc, char** argv) {
  CLI::App app{"Replay a segmentation ops script (paint, region growing, region growing with a distance\n"
               "limit, threshold region growing; undo/redo) on a volume and write the label map. A studio\n"
               "session's --ops-log replays to the studio's result byte for byte.",
               "jointsynth segment"};
  std::string volume_path, script_path, out_path, labels_path;
  bool force = false;
  app.add_option("VOLUME", volume_path, "scan volume (NIfTI, NRRD, MetaImage, or a DICOM series folder)")->required();
  app.add_option("--script", script_path, "ops script (TOML)")->required();
  app.add_option("--out", out_path,
                 "label map to write: .seg.nrrd (3D Slicer segments) or .nii.gz/.nii/.nrrd/.mha; an "
                 "ITK-SNAP .label.txt is written alongside")
      ->required();
  app.add_option("--labels", labels_path, "start from this label map (default: all background)");
  app.add_flag("--force", force, "overwrite --out and its .label.txt if they exist");
  app.footer(kSegScriptFormatHelp);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParse(app, e);
  }
  for (const std::string& path : {out_path, LabelDescriptionPath(out_path)})
    if (std::optional<Error> there = RefuseExistingOutput(path, force)) return ReportError(*there);

  Expected<SegScript> script = ReadSegScript(script_path);
  if (!script) return ReportError(script.error());
  Expected<ScalarImage> image = ReadFiniteScalarImage(volume_path);
  if (!image) return ReportError(image.error());
  Expected<LabelImage> labels = ReadStartLabels(*image, labels_path);
  if (!labels) return ReportError(labels.error());
  SegSession session(std::move(*image), std::move(*labels), script->structures);
  const auto start = std::chrono::steady_clock::now();
  if (Expected<bool> ok = session.Replay(*script, script_path); !ok) return ReportError(ok.error());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (Expected<bool> ok = WriteSegmentation(session.labels(), session.structures(), out_path); !ok)
    return ReportError(ok.error());
  int64_t marked = 0;
  for (const uint16_t l : session.labels().data) marked += l != 0;
  Note("%zu entries replayed in %s s; %lld labelled voxels", script->entries.size(), FormatShort(seconds, 3).c_str(),
       static_cast<long long>(marked));
  std::printf("%s\n%s\n", out_path.c_str(), LabelDescriptionPath(out_path).c_str());
  return kExitOk;
}

}  // namespace jointsynth::tools
