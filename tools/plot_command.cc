// jointsynth plot RUN_DIR [--vs OTHER_RUN] [--out DIR] [--format svg|png] [--force]
// Plots a run's path (path.csv): the joint coordinates against the stepped value (dofs.svg) and f, A,
// D against it (measures.svg), optionally overlaying a second run, into RUN_DIR/plots (where the
// report puts them) unless --out says otherwise; files already there need --force. PLplot
// (bridge/render/plot.h).
#include <cstdio>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "bridge/render/plot.h"
#include "sim/run/run_files.h"
#include "sim/run/run_report.h"
#include "sim/scene/scene_file.h"
#include "tools/cli_util.h"
#include "tools/command.h"

namespace jointsynth::tools {

int PlotMain(int argc, char** argv) {
  CLI::App app{"Plot a run's path of motion: the six DOFs and the measures f, A, D against the stepped value.",
               "jointsynth plot"};
  std::string run_dir, vs_dir, out_dir, format_name = "svg";
  int width = 1200, height = 900;
  bool force = false;
  app.add_option("RUN_DIR", run_dir, "run folder (path.csv, scene.toml)")->required();
  app.add_option("--vs", vs_dir, "a second run folder to overlay");
  app.add_option("--out", out_dir, "folder for dofs.<fmt> and measures.<fmt> (default: RUN_DIR/plots)");
  app.add_flag("--force", force, "replace dofs.<fmt> and measures.<fmt> where they exist");
  app.add_option("--format", format_name, "svg or png")->default_val(format_name);
  app.add_option("--width", width, "page width, pixels (points for SVG)")->default_val(width)
      ->check(Checked(NumberRule{100, 8000, true, false, false, "pixels"}));
  app.add_option("--height", height, "page height")->default_val(height)
      ->check(Checked(NumberRule{100, 8000, true, false, false, "pixels"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParse(app, e);
  }
  Expected<PlotFormat> format = ParsePlotFormat(format_name);
  if (!format.ok()) return ReportError(format.error());
  namespace fs = std::filesystem;
  const auto name_of = [](const std::string& dir) {
    const fs::path p = fs::path(dir).lexically_normal();
    return (p.has_filename() ? p.filename() : p.parent_path().filename()).string();
  };
  std::vector<PathTable> runs;
  std::string step_label;
  for (const std::string& dir : {run_dir, vs_dir}) {
    if (dir.empty()) continue;
    if (std::optional<Error> bad = CheckRunFolder(dir)) return ReportError(*bad);  // the files as the run wrote them
    Expected<SceneSpec> spec = LoadSceneFile(fs::path(dir) / "scene.toml");
    if (!spec.ok()) return ReportError(spec.error());
    const std::string label = StepAxisLabel(*spec);
    if (step_label.empty()) step_label = label;
    else if (label != step_label)
      Note("warning: the runs step different DOFs (%s, %s)\n", step_label.c_str(),
                   label.c_str());
    Expected<PathTable> table = ReadPathCsv(fs::path(dir) / "path.csv", name_of(dir));
    if (!table.ok()) return ReportError(table.error());
    runs.push_back(std::move(table).value());
  }
  if (runs.size() == 2 && runs[0].name == runs[1].name) {
    runs[0].name += " (1)";
    runs[1].name += " (2)";
  }
  const fs::path out = out_dir.empty() ? fs::path(run_dir) / "plots" : fs::path(out_dir);
  const std::string ext = *format == PlotFormat::kSvg ? ".svg" : ".png";
  for (const char* stem : {"dofs", "measures"})
    if (std::optional<Error> there = RefuseExistingOutput(out / (stem + ext), force)) return ReportError(*there);
  Expected<std::vector<fs::path>> written =
      WritePathPlots(runs, step_label, out, *format, width, height,
                     runs.size() == 1 ? runs[0].name : runs[0].name + " vs " + runs[1].name);
  if (!written.ok()) return ReportError(written.error());
  for (const fs::path& p : *written) std::printf("%s\n", p.c_str());
  return kExitOk;
}

}  // namespace jointsynth::tools
