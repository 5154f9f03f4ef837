// The readers of a run folder and of a map folder: path.csv (bridge/render/plot.h, ReadPathCsv),
// transforms.csv (sim/run/transforms_csv.h), run.json's file record (sim/run/run_files.h,
// CheckRunFolder) and a map's state.txt with its journal (sim/rom/rom_files.h, ParseRomState).
// The input is split at lines "--" into up to six files: path.csv, transforms.csv, run.json,
// scene.toml, a map's state.txt and its state_nodes.txt, in that order (a seed corpus entry is a
// real folder's files joined so); the file readers read them from a folder of this process.
// Besides "no crash": what each reader promises on success.
//  - path.csv: every column has a value per row; a feasible row (finite f) has a finite pose;
//  - transforms.csv: rigid rotations, each step once and in one direction;
//  - the map state: at most the grid's nodes, and written back it reads back the same records.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bridge/render/plot.h"
#include "sim/rom/rom_files.h"
#include "sim/run/run_files.h"
#include "sim/run/transforms_csv.h"
#include "tests/fuzz/fuzz_check.h"

namespace {

namespace fs = std::filesystem;
using namespace jointsynth;

const fs::path& Folder() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("jointsynth_fuzz_run_folder_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

void Put(const fs::path& file, const std::string& text) { std::ofstream(file, std::ios::binary) << text; }

const RomGrid& Grid() {
  static const RomGrid grid = [] {
    Expected<RomAxis> a = ParseRomAxis("yaw=-1:1:1");
    Expected<RomAxis> b = ParseRomAxis("roll=-2:2:1");
    return std::move(MakeRomGrid(std::move(a).value(), std::move(b).value())).value();
  }();
  return grid;
}

void CheckPath(const fs::path& file) {
  const Expected<PathTable> t = ReadPathCsv(file);
  if (!t.ok()) {
    JOINTSYNTH_FUZZ_CHECK(!t.error().ToString().empty(), "an error has a message");
    return;
  }
  const size_t n = t->rows();
  JOINTSYNTH_FUZZ_CHECK(n > 0, "a path has rows");
  for (const std::vector<double>* column : {&t->volume_mm3, &t->D_mm, &t->area_mm2, &t->f, &t->seconds})
    JOINTSYNTH_FUZZ_CHECK(column->size() == n, "every measure column has a value per row");
  for (const std::vector<double>& d : t->dof) JOINTSYNTH_FUZZ_CHECK(d.size() == n, "every DOF column has a value per row");
  for (size_t r = 0; r < n; ++r)
    if (std::isfinite(t->f[r]))
      for (const std::vector<double>& d : t->dof) JOINTSYNTH_FUZZ_CHECK(std::isfinite(d[r]), "a feasible row has a pose");
}

void CheckTransforms(const fs::path& file) {
  const Expected<std::vector<StepTransform>> steps = ReadTransformsCsv(file);
  if (!steps.ok()) return;
  for (size_t k = 0; k < steps->size(); ++k) {
    const Eigen::Matrix3d R = (*steps)[k].motion_W.linear();
    JOINTSYNTH_FUZZ_CHECK((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-6,
                          "a rigid rotation");
    if (k >= 1) JOINTSYNTH_FUZZ_CHECK((*steps)[k].step != (*steps)[k - 1].step, "each step once");
    if (k >= 2)
      JOINTSYNTH_FUZZ_CHECK(((*steps)[k].step > (*steps)[k - 1].step) == ((*steps)[k - 1].step > (*steps)[k - 2].step),
                            "the steps go one way");
  }
}

void CheckRomState(const std::string& state, const std::string& journal) {
  const Expected<std::vector<RomNode>> nodes = ParseRomState(state, journal, Grid(), PoseVector::Zero(), Folder());
  if (!nodes.ok()) {
    JOINTSYNTH_FUZZ_CHECK(!nodes.error().ToString().empty(), "an error has a message");
    return;
  }
  JOINTSYNTH_FUZZ_CHECK(nodes->size() <= static_cast<size_t>(Grid().nodes()), "at most the grid's nodes");
  RomJournal position;
  const std::string journal_again = RomJournalText(*nodes, &position);
  const std::string state_again = RomStateText(Grid(), position);
  const Expected<std::vector<RomNode>> again = ParseRomState(state_again, journal_again, Grid(), PoseVector::Zero(), Folder());
  JOINTSYNTH_FUZZ_CHECK(again.ok(), "the written state reads back");
  JOINTSYNTH_FUZZ_CHECK(again->size() == nodes->size(), "as many nodes");
  RomJournal twice;
  JOINTSYNTH_FUZZ_CHECK(RomJournalText(*again, &twice) == journal_again, "writing is a fixed point");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  size_t start = 0;
  while (parts.size() < 5) {
    const size_t cut = input.find("\n--\n", start);
    if (cut == std::string::npos) break;
    parts.push_back(input.substr(start, cut + 1 - start));
    start = cut + 4;
  }
  parts.push_back(input.substr(start));
  parts.resize(6);
  const fs::path dir = Folder();
  Put(dir / "path.csv", parts[0]);
  Put(dir / "transforms.csv", parts[1]);
  Put(dir / "run.json", parts[2]);
  Put(dir / "scene.toml", parts[3]);
  CheckPath(dir / "path.csv");
  CheckTransforms(dir / "transforms.csv");
  const std::optional<Error> folder = CheckRunFolder(dir);
  if (folder) JOINTSYNTH_FUZZ_CHECK(!folder->ToString().empty(), "an error has a message");
  CheckRomState(parts[4], parts[5]);
  return 0;
}
