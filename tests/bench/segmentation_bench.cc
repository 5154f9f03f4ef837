// One region-growing click on the subtalar-size phantom (256 × 256 × 86, voxel/imaging/scan_phantom.h),
// seeded in the talus cartilage: per slice in each plane and in 3D; and the studio's per-view redraw
// (render one slice at 420 px and PNG-encode it). Run the binary directly for figures.
#include <benchmark/benchmark.h>

#include "voxel/imaging/scan_phantom.h"
#include "voxel/segmentation/segmentation.h"
#include "voxel/segmentation/slice_display.h"

namespace jointsynth {
namespace {

struct Fixture {
  ScanPhantom phantom;
  LabelImage empty;
  Eigen::Vector3i seed;
  Fixture() {
    PhantomOptions o;
    o.dims = {256, 256, 86};
    phantom = std::move(MakeScanPhantom(o).value());
    empty = phantom.labels;
    std::fill(empty.data.begin(), empty.data.end(), 0);
    // The talus cartilage voxel whose 3×3×3 neighbourhood is most talus cartilage.
    const LabelImage& t = phantom.labels;
    const ImageGeometry& g = t.geometry;
    int best = -1;
    for (int k = 1; k < g.dims.z() - 1; ++k)
      for (int j = 1; j < g.dims.y() - 1; ++j)
        for (int i = 1; i < g.dims.x() - 1; ++i) {
          if (t.at(i, j, k) != kTalusCartilage) continue;
          int n = 0;
          for (int c = -1; c <= 1; ++c)
            for (int b = -1; b <= 1; ++b)
              for (int a = -1; a <= 1; ++a) n += t.at(i + a, j + b, k + c) == kTalusCartilage;
          if (n > best) best = n, seed = {i, j, k};
        }
  }
};

const Fixture& Get() {
  static const Fixture f;
  return f;
}

void BM_GrowClick(benchmark::State& state) {
  const Fixture& f = Get();
  SegmentationOp op;
  op.tool = static_cast<SegTool>(state.range(1));
  op.plane = static_cast<SlicePlane>(state.range(0));
  op.seed_ijk = f.seed;
  op.label = kTalusCartilage;
  op.window_vox = 1;
  op.deviation = 4.0;
  op.radius_mm = 1000.0;
  op.lower = 550 * 0.9 - 80;
  op.upper = 550 * 1.1 + 80;
  LabelImage labels = f.empty;
  int64_t changed = 0;
  for (auto _ : state) {
    Expected<SegmentationResult> r = ApplySegmentation(f.phantom.image, labels, op);
    changed = r->changed_voxels;
    // Undo (as the studio's undo would), outside the timing.
    state.PauseTiming();
    for (const VoxelChange& c : r->changes) labels.data[c.index] = c.before;
    state.ResumeTiming();
  }
  state.counters["voxels"] = static_cast<double>(changed);
  state.SetLabel(std::string(ToString(op.plane)) + " " + std::string(ToString(op.tool)));
}
BENCHMARK(BM_GrowClick)
    ->ArgsProduct({{0, 1, 2, 3}, {static_cast<int>(SegTool::kGrow), static_cast<int>(SegTool::kGrowThreshold)}})
    ->Unit(benchmark::kMillisecond);

void BM_RenderView(benchmark::State& state) {
  const Fixture& f = Get();
  SliceRenderOptions o;
  o.plane = static_cast<SlicePlane>(state.range(0));
  o.index = f.seed[FixedAxis(o.plane)];
  o.width_px = 420;
  o.structures = DefaultStructures();
  o.highlight_label = kTalusCartilage;
  const std::array<double, 2> range = IntensityRange(f.phantom.image);
  size_t bytes = 0;
  for (auto _ : state) {
    Expected<RgbImage> img = RenderSlice(f.phantom.image, &f.phantom.labels, o, range);
    bytes = EncodePng(*img, 1).size();
  }
  state.counters["png_bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_RenderView)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace jointsynth

BENCHMARK_MAIN();
