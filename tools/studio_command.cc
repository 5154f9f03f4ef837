// jointsynth studio VOLUME [--labels L] [--out FILE] [--port P] [--ops-log FILE] [--force]
// The segmentation studio (docs/method.md#modelling): a local web page with three linked multiplanar views and the
// thesis's four tools, served on 127.0.0.1 only (tools/studio/studio_server.h).
#include <pthread.h>
#include <signal.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>

#include "tools/cli_util.h"
#include "tools/command.h"
#include "tools/studio/studio_server.h"
#include "voxel/segmentation/seg_script.h"
#include "voxel/segmentation/seg_session.h"
#include "voxel/imaging/volume_io.h"

namespace jointsynth::tools {
namespace {

// Volume path without its extension(s), for the default output name.
std::string Stem(const std::string& path) {
  const std::filesystem::path p(path);
  std::string name = p.filename().string();
  const size_t dot = name.find('.');
  if (dot != std::string::npos && dot > 0) name = name.substr(0, dot);
  return (p.parent_path() / name).string();
}

}  // namespace

int StudioMain(int argc, char** argv) {
  CLI::App app{"Segment a volume in the browser: three linked multiplanar views, paint / region growing /\n"
               "distance-limited growing / threshold growing, undo/redo, colour-map editor, structure colours\n"
               "and highlight, nested zoom. Serves 127.0.0.1 only and prints the address. Every operation is\n"
               "appended to the ops log, which `jointsynth segment` replays to the same label map.",
               "jointsynth studio"};
  std::string volume_path, labels_path, out_path, ops_log, structures_path;
  int port = 8080;
  bool force = false;
  app.add_option("VOLUME", volume_path, "scan volume (NIfTI, NRRD, MetaImage, or a DICOM series folder)")->required();
  app.add_option("--labels", labels_path, "start from this label map (default: all background)");
  app.add_option("--out", out_path,
                 "where Save writes the label map (.seg.nrrd or a volume format; default: --labels if given, "
                 "else VOLUME_labels.seg.nrrd)");
  app.add_option("--port", port, "TCP port on 127.0.0.1 (default 8080; 0 picks a free port)")
      ->check(Checked(CountRule(65535, false, "a TCP port")));
  app.add_option("--ops-log", ops_log, "ops script to append every operation to (default: OUT.ops.toml)");
  app.add_option("--structures", structures_path, "ops script whose [[structure]] tables name the structures");
  app.add_flag("--force", force, "overwrite an existing ops log");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParse(app, e);
  }
  if (out_path.empty()) out_path = labels_path.empty() ? Stem(volume_path) + "_labels.seg.nrrd" : labels_path;
  if (ops_log.empty()) ops_log = out_path + ".ops.toml";

  std::vector<Structure> structures = DefaultStructures();
  if (!structures_path.empty()) {
    Expected<SegScript> script = ReadSegScript(structures_path);
    if (!script) return ReportError(script.error());
    structures = script->structures;
  }
  Expected<ScalarImage> image = ReadFiniteScalarImage(volume_path);
  if (!image) return ReportError(image.error());
  Expected<LabelImage> labels = ReadStartLabels(*image, labels_path);
  if (!labels) return ReportError(labels.error());
  SegSession session(std::move(*image), std::move(*labels), structures);
  if (Expected<bool> ok = session.OpenOpsLog(ops_log, force); !ok) return ReportError(ok.error());

  studio::StudioServer server(session, studio::StudioOptions{port, out_path});
  Expected<int> bound = server.Bind();
  if (!bound) return ReportError(bound.error());
  // Stop cleanly on Ctrl-C / SIGTERM: a thread waits for the signal, then stops the server.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::thread waiter([&] {
    int sig = 0;
    sigwait(&signals, &sig);
    server.Stop();
  });
  std::printf("http://127.0.0.1:%d/\n", *bound);
  std::fflush(stdout);
  Note("saving to %s, ops log %s; Ctrl-C stops\n", out_path.c_str(), ops_log.c_str());
  server.Run();
  // Wake the waiter if Run ended for another reason.
  pthread_kill(waiter.native_handle(), SIGTERM);
  waiter.join();
  return kExitOk;
}

}  // namespace jointsynth::tools
