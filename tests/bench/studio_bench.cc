// The studio's slice route under concurrent load: the HTTP server (tools/studio/studio_server.h)
// in-process on a free port over the subtalar-size phantom (256 × 256 × 86), and N clients that
// each GET one 4096-px axial slice (a different one each) at the same time. One iteration is one
// batch of N requests; the wall time per batch against N shows whether slices render in parallel
// (on C cores, a batch of N <= C slices takes about as long as one) or one at a time (N times as
// long). Every request must answer 200 with a PNG; a failed or timed-out one fails the run.
// The project's headers come first: httplib.h (through OpenSSL) defines macros that break Eigen's
// headers included after it.
#include "tools/studio/studio_server.h"
#include "voxel/imaging/scan_phantom.h"
#include "voxel/segmentation/seg_session.h"

#include <httplib.h>

#include <benchmark/benchmark.h>

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace jointsynth::studio {
namespace {

class Served {
 public:
  Served() {
    PhantomOptions o;
    o.dims = {256, 256, 86};
    ScanPhantom phantom = std::move(MakeScanPhantom(o).value());
    LabelImage labels = phantom.labels;
    session_ = std::make_unique<SegSession>(std::move(phantom.image), std::move(labels), DefaultStructures());
    const std::string save = (std::filesystem::temp_directory_path() / "studio_bench.seg.nrrd").string();
    server_ = std::make_unique<StudioServer>(*session_, StudioOptions{0, save});
    port_ = server_->Bind().value();
    thread_ = std::thread([this] { server_->Run(); });
    slices_ = session_->image().geometry.dims.z();
  }
  ~Served() {
    server_->Stop();
    thread_.join();
  }
  Served(const Served&) = delete;
  Served& operator=(const Served&) = delete;

  int port() const { return port_; }
  int slices() const { return slices_; }

 private:
  std::unique_ptr<SegSession> session_;
  std::unique_ptr<StudioServer> server_;
  std::thread thread_;
  int port_ = 0;
  int slices_ = 0;
};

Served& Get() {
  static Served served;
  return served;
}

// One GET of an axial slice `width` px wide; true on 200 with a PNG body.
bool FetchSlice(int port, int index, int width) {
  httplib::Client client("127.0.0.1", port);
  client.set_connection_timeout(10);
  client.set_read_timeout(120);
  const std::string path = "/api/slice?plane=axial&index=" + std::to_string(index) + "&width=" + std::to_string(width);
  const httplib::Result res = client.Get(path.c_str());
  return res && res->status == 200 && res->body.size() > 8 && res->body.compare(1, 3, "PNG") == 0;
}

void BM_ConcurrentSlices(benchmark::State& state) {
  Served& served = Get();
  const int clients = static_cast<int>(state.range(0));
  const int width = static_cast<int>(state.range(1));
  int batch = 0;
  for (auto _ : state) {
    std::atomic<int> failed{0};
    std::vector<std::thread> threads;
    threads.reserve(clients);
    for (int c = 0; c < clients; ++c) {
      const int index = (batch * clients + c) % served.slices();
      threads.emplace_back([&, index] {
        if (!FetchSlice(served.port(), index, width)) failed.fetch_add(1);
      });
    }
    for (std::thread& t : threads) t.join();
    ++batch;
    if (failed.load() > 0) {
      state.SkipWithError((std::to_string(failed.load()) + " of " + std::to_string(clients) +
                           " slice requests failed or timed out").c_str());
      break;
    }
  }
  state.counters["slices_per_s"] =
      benchmark::Counter(static_cast<double>(clients), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["hardware_threads"] = static_cast<double>(std::thread::hardware_concurrency());
}
// {clients at once, slice width in px}: 1, 2, 4 and 40 clients of 4096-px slices (the figures) and
// of 512-px slices (ctest's smoke run).
BENCHMARK(BM_ConcurrentSlices)
    ->ArgsProduct({{1, 2, 4, 40}, {512, 4096}})
    ->ArgNames({"clients", "width"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace jointsynth::studio

BENCHMARK_MAIN();
