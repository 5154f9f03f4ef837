// jointsynth: predict a joint's path of motion from one scan. Dispatches to the subcommands.
#include <cerrno>
#include <csignal>
#include <filesystem>
#include <string>
#include <cstdio>
#include <cstring>
#include <iterator>

#include "tools/cli_util.h"
#include "tools/command.h"

namespace jointsynth::tools {
// One declaration and one table row per subcommand (tools/<name>_command.cc).
int ContactMain(int argc, char** argv);
int SimulateMain(int argc, char** argv);
int ExhaustiveMain(int argc, char** argv);
int ValidateMain(int argc, char** argv);
int CompareMain(int argc, char** argv);
int SceneMain(int argc, char** argv);
int JointSceneMain(int argc, char** argv);
int ReformatMain(int argc, char** argv);
int ResampleMain(int argc, char** argv);
int PhantomMain(int argc, char** argv);
int PhantomJointMain(int argc, char** argv);
int RenderMain(int argc, char** argv);
int PlotMain(int argc, char** argv);
int ExportMain(int argc, char** argv);
int SegmentMain(int argc, char** argv);
int SliceMain(int argc, char** argv);
int StudioMain(int argc, char** argv);
int VoxelizeMain(int argc, char** argv);
int InvivoMain(int argc, char** argv);
int RomMain(int argc, char** argv);
int BenchMain(int argc, char** argv);
// `version` takes no options but --help (its usage, not the version); anything else is a usage error.
int VersionMain(int argc, char** argv) {
  if (argc == 2 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h"))) {
    std::printf("Print the version (also: jointsynth --version, -V).\nUsage: jointsynth version\n");
    return kExitOk;
  }
  if (argc > 1) {
    Note("unexpected argument '%s': version takes none (see jointsynth version --help)", argv[1]);
    return kExitUsage;
  }
  std::printf("jointsynth %s\n", JOINTSYNTH_VERSION);
  return kExitOk;
}

constexpr Command kCommands[] = {
    {"contact", "evaluate one pose: overlap volume, contact area, V0-solved y, D and f", ContactMain},
    {"simulate", "synthesise the path of motion (stepped Fletcher-Reeves) into a run folder", SimulateMain},
    {"invivo", "score a synthesised path against measured kinematics, beside two baselines", InvivoMain},
    {"rom", "range-of-motion map: two DOFs on a grid, the others optimised per node (heat maps, region)", RomMain},
    {"exhaustive", "the exhaustive baseline over the scene's [exhaustive] grid", ExhaustiveMain},
    {"validate", "run the thesis's synthetic validation cases and check the expected behaviour", ValidateMain},
    {"compare", "run a scene with both methods (thesis, robust): side-by-side table and overlaid plots", CompareMain},
    {"scene", "check a scene file and print it fully resolved (--print, --json)", SceneMain},
    {"joint-scene", "write a complete subtalar scene from two bones: frame, anatomy and V0 derived, commented", JointSceneMain},
    {"reformat", "permute/flip a volume's axes, keeping every voxel's world position", ReformatMain},
    {"resample", "resample a volume to cubic voxels (trilinear; --labels: nearest)", ResampleMain},
    {"phantom", "write a scan-like two-bone MR phantom and its label map", PhantomMain},
    {"phantom-joint", "write a screw-joint phantom with a known axis: labels, scene and truth", PhantomJointMain},
    {"segment", "replay a segmentation ops script on a volume into a label map", SegmentMain},
    {"slice", "render one slice (colour map, labels, highlight, zoom) to PNG", SliceMain},
    {"studio", "segment a volume in the browser (local server on 127.0.0.1)", StudioMain},
    {"render", "render a run as an animation (mp4, gif, png) or one pose as a PNG (OSMesa)", RenderMain},
    {"plot", "plot a run's DOFs and f, A, D against the step (PLplot; --vs overlays a second run)", PlotMain},
    {"export", "export per-step surfaces with the contact patch (vtp + pvd, stl, ply)", ExportMain},
    {"voxelize", "voxelise a closed mesh into a label map (label 1) that overlays it (LPS)", VoxelizeMain},
    {"bench", "time a scene on this machine: load, one evaluation, N steps, default vs --threads 1 --no-cull", BenchMain},
    {"version", "print the version", VersionMain},
};
}  // namespace jointsynth::tools

int main(int argc, char** argv) {
  using namespace jointsynth::tools;
  // A file size limit (`ulimit -f`) must make a write fail with an error we report (exit 1, no
  // partial file: every writer checks what reached the disk), not kill the process with SIGXFSZ.
  std::signal(SIGXFSZ, SIG_IGN);
  const auto usage = [](std::FILE* out) {
    std::fprintf(out, "usage: jointsynth COMMAND [options]   (jointsynth COMMAND --help for details)\n"
                      "       jointsynth --version | -V\n\ncommands:\n");
    for (const Command& c : kCommands) std::fprintf(out, "  %-12s %s\n", c.name, c.summary);
  };
  if (argc < 2) {
    usage(stderr);
    return kExitUsage;
  }
  if (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
    usage(stdout);
    return kExitOk;
  }
  if (!std::strcmp(argv[1], "--version") || !std::strcmp(argv[1], "-V")) return VersionMain(argc - 1, argv + 1);
  for (const Command& c : kCommands)
    if (!std::strcmp(argv[1], c.name)) {
      SetCommandName(c.name);  // every message of the command starts "jointsynth <command>: "
      // A file-system call that throws (a symbolic link that loops, a folder that vanished, a
      // permission) is bad input from the environment: one line naming the path, exit 1.
      try {
        return c.run(argc - 1, argv + 1);
      } catch (const std::filesystem::filesystem_error& e) {
        std::string reason = e.code().message();
        if (e.code().value() == ELOOP) reason += " (a symbolic link that points to itself?)";
        const std::string path = !e.path1().empty() ? e.path1().string() : "(a file)";
        Note("%s: %s", path.c_str(), reason.c_str());
        return kExitBadInput;
      }
    }
  Note("unknown command '%s'", argv[1]);
  usage(stderr);
  return kExitUsage;
}
