#include "tools/studio/studio_server.h"

#include <httplib.h>

#include <sys/socket.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <shared_mutex>
#include <thread>
#include <vector>
#include <nlohmann/json.hpp>

#include "tools/studio/studio_assets.h"
#include "voxel/segmentation/segmentation_io.h"
#include "voxel/segmentation/slice_display.h"

namespace jointsynth::studio {
namespace {

using Json = nlohmann::json;

void SendJson(httplib::Response& res, const Json& j, int status = 200) {
  res.status = status;
  res.set_content(j.dump(), "application/json");
}

void SendError(httplib::Response& res, int status, const Error& e) {
  SendJson(res, Json{{"error", e.ToString()}}, status);
}

Json StructuresJson(const std::vector<Structure>& structures) {
  Json a = Json::array();
  for (const Structure& s : structures)
    a.push_back({{"label", s.label}, {"name", s.name}, {"color", s.color_rgb}, {"alpha", s.alpha}});
  return a;
}

constexpr size_t kStudioWorkers = 8;      // connections served at once
constexpr size_t kStudioMaxQueued = 64;   // accepted connections waiting for a worker

// A fixed pool of workers with a bounded queue of accepted connections. When the queue is full,
// enqueue waits (the accept loop stops taking connections; the kernel's backlog holds them), so a
// flood of slow requests cannot grow memory or threads without bound.
class BoundedPool : public httplib::TaskQueue {
 public:
  BoundedPool(size_t workers, size_t max_queued) : max_queued_(max_queued) {
    for (size_t i = 0; i < workers; ++i) threads_.emplace_back([this] { Work(); });
  }
  ~BoundedPool() override { shutdown(); }
  void enqueue(std::function<void()> fn) override {
    std::unique_lock lock(mutex_);
    space_.wait(lock, [&] { return jobs_.size() < max_queued_ || shutdown_; });
    if (shutdown_) {
      lock.unlock();
      fn();  // the job closes its socket; never drop it
      return;
    }
    jobs_.push_back(std::move(fn));
    work_.notify_one();
  }
  void shutdown() override {
    {
      std::lock_guard lock(mutex_);
      if (shutdown_ && threads_.empty()) return;
      shutdown_ = true;
    }
    work_.notify_all();
    space_.notify_all();
    for (std::thread& t : threads_) t.join();
    threads_.clear();
  }

 private:
  void Work() {
    for (;;) {
      std::function<void()> fn;
      {
        std::unique_lock lock(mutex_);
        work_.wait(lock, [&] { return !jobs_.empty() || shutdown_; });
        if (jobs_.empty()) return;  // shut down and drained
        fn = std::move(jobs_.front());
        jobs_.pop_front();
      }
      space_.notify_one();
      fn();
    }
  }
  const size_t max_queued_;
  std::vector<std::thread> threads_;
  std::deque<std::function<void()>> jobs_;
  bool shutdown_ = false;
  std::mutex mutex_;
  std::condition_variable work_, space_;
};

}  // namespace

struct StudioServer::Impl {
  SegSession& session;
  StudioOptions options;
  httplib::Server server;
  // Guards session and display: shared for the read-only routes (slices render in parallel),
  // exclusive for the ones that change them.
  std::shared_mutex mutex;
  DisplaySettings display;
  std::mutex save_mutex;  // one save at a time
  std::array<double, 2> range{};
  int port = 0;

  Impl(SegSession& s, StudioOptions o) : session(s), options(std::move(o)) {
    range = IntensityRange(session.image());
  }

  bool HostAllowed(const httplib::Request& req) const {
    const std::string host = req.get_header_value("Host");
    const std::string p = std::string(":") + std::to_string(port);
    return host == std::string("127.0.0.1") + p || host == std::string("localhost") + p;
  }

  bool OriginAllowed(const httplib::Request& req) const {
    if (req.method == "GET" || !req.has_header("Origin")) return true;
    const std::string origin = req.get_header_value("Origin");
    const std::string p = std::string(":") + std::to_string(port);
    return origin == std::string("http://127.0.0.1") + p || origin == std::string("http://localhost") + p;
  }

  Json Info() {
    const ImageGeometry& g = session.image().geometry;
    Json planes = Json::object();
    for (SlicePlane p : {SlicePlane::kSagittal, SlicePlane::kCoronal, SlicePlane::kAxial}) {
      const Eigen::Vector2i size = SliceSize(g, p);
      const Eigen::Vector2d px = SlicePixel_mm(g, p);
      const SliceAxes a = AxesOf(p);
      planes[std::string(ToString(p))] = {{"size", {size.x(), size.y()}},
                                          {"pixel_mm", {px.x(), px.y()}},
                                          {"count", SliceCount(g, p)},
                                          {"axes", {a.fixed, a.u, a.v}},
                                          {"flip_v", a.flip_v}};
    }
    return {{"dims", {g.dims.x(), g.dims.y(), g.dims.z()}},
            {"spacing_mm", {g.spacing_mm.x(), g.spacing_mm.y(), g.spacing_mm.z()}},
            {"planes", planes},
            {"structures", StructuresJson(session.structures())},
            {"range", range},
            {"revision", session.revision()},
            {"can_undo", session.CanUndo()},
            {"can_redo", session.CanRedo()},
            {"save_path", options.save_path}};
  }

  /// The server's limits and guards: payload size, an exclusive bind, timeouts, the bounded worker
  /// pool, the Host/Origin/Content-Type checks and the catch-all error.
  void Configure() {
    server.set_payload_max_length(options.max_body_bytes);
    // Exclusive bind: SO_REUSEADDR only (a restart may rebind a port in TIME_WAIT), never cpp-httplib's
    // default SO_REUSEPORT, with which a second studio on the same port also bound and requests
    // split between the two sessions.
    server.set_socket_options([](socket_t sock) {
      int yes = 1;
      ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    });
    // Bounded timeouts: a half-open or idle connection holds a worker for at most ~2 s.
    server.set_read_timeout(2, 0);
    server.set_write_timeout(5, 0);
    server.set_keep_alive_timeout(1);
    server.set_keep_alive_max_count(100);
    server.new_task_queue = [] { return new BoundedPool(kStudioWorkers, kStudioMaxQueued); };
    server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      if (!HostAllowed(req)) {
        SendError(res, 403, Error{"", 0, "Host", "only 127.0.0.1 and localhost on this port are served"});
        return httplib::Server::HandlerResponse::Handled;
      }
      if (!OriginAllowed(req)) {
        std::string origin = req.get_header_value("Origin").substr(0, 200);
        SendError(res, 403, Error{"", 0, "Origin",
                                  "a request from the page at '" + origin + "' is refused; only the studio's own page (http://127.0.0.1:" +
                                      std::to_string(port) + ") may change the session"});
        return httplib::Server::HandlerResponse::Handled;
      }
      if (req.method == "POST" && req.get_header_value("Content-Type").rfind("application/json", 0) != 0) {
        SendError(res, 415, Error{"", 0, "Content-Type", "expected application/json"});
        return httplib::Server::HandlerResponse::Handled;
      }
      return httplib::Server::HandlerResponse::Unhandled;
    });
    server.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
      SendError(res, 500, Error{"", 0, "", "internal error"});
    });
  }

  /// GET /api/slice: a slice rendered with the current display settings, as PNG.
  void ServeSlice(const httplib::Request& req, httplib::Response& res) {
    std::vector<std::pair<std::string, std::string>> params(req.params.begin(), req.params.end());
    std::shared_lock lock(mutex);
    Expected<SliceRequest> q = ParseSliceQuery(params, session.image().geometry);
    if (!q) return SendError(res, 400, q.error());
    SliceRenderOptions o;
    o.plane = q->plane;
    o.index = q->index;
    o.width_px = q->width_px;
    o.zoom_stack = q->zoom;
    o.colormap = display.colormap;
    o.auto_window = display.auto_window;
    o.window_lo = display.window_lo;
    o.window_hi = display.window_hi;
    o.shading = display.shading;
    o.highlight_label = display.highlight_label;
    o.highlight_gain = display.highlight_gain;
    o.structures = session.structures();
    if (options.before_render) options.before_render();
    Expected<RgbImage> img = RenderSlice(session.image(), &session.labels(), o, range);
    lock.unlock();  // the PNG is encoded outside the lock
    if (!img) return SendError(res, 400, img.error());
    const std::vector<uint8_t> png = EncodePng(*img, 1);
    res.set_content(reinterpret_cast<const char*>(png.data()), png.size(), "image/png");
    res.set_header("Cache-Control", "no-store");
  }

  void Routes() {
    Configure();
    for (const Asset& asset : Assets()) {
      const std::string path = asset.path == std::string("/index.html") ? "/" : asset.path;
      server.Get(path, [&asset](const httplib::Request&, httplib::Response& res) {
        res.set_content(reinterpret_cast<const char*>(asset.data), asset.size, asset.mime);
        res.set_header("Cache-Control", "no-store");
      });
    }
    server.Get("/api/info", [this](const httplib::Request&, httplib::Response& res) {
      std::shared_lock lock(mutex);
      SendJson(res, Info());
    });
    server.Get("/api/stats", [this](const httplib::Request&, httplib::Response& res) {
      std::shared_lock lock(mutex);
      std::map<int, int64_t> counts;
      for (uint16_t l : session.labels().data) ++counts[l];
      Json j = Json::object();
      for (const auto& [l, n] : counts) j[std::to_string(l)] = n;
      SendJson(res, {{"counts", j}, {"revision", session.revision()}});
    });
    server.Get("/api/slice", [this](const httplib::Request& req, httplib::Response& res) { ServeSlice(req, res); });
    server.Post("/api/op", [this](const httplib::Request& req, httplib::Response& res) {
      std::lock_guard lock(mutex);
      Expected<SegmentationOp> op = session.ParseOpRequest(req.body);
      if (!op) return SendError(res, 400, op.error());
      const auto start = std::chrono::steady_clock::now();
      Expected<SegmentationResult> r = session.Apply(*op);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      if (!r) return SendError(res, 400, r.error());
      SendJson(res, {{"unmarked", r->unmarked},
                     {"region_voxels", r->region_voxels},
                     {"changed_voxels", r->changed_voxels},
                     {"mean", r->mean},
                     {"sigma", r->sigma},
                     {"lower", r->lower},
                     {"upper", r->upper},
                     {"seed", {op->seed_ijk.x(), op->seed_ijk.y(), op->seed_ijk.z()}},
                     {"ms", ms},
                     {"revision", session.revision()},
                     {"can_undo", session.CanUndo()},
                     {"can_redo", session.CanRedo()}});
    });
    const auto undo_redo = [this](bool undo) {
      return [this, undo](const httplib::Request&, httplib::Response& res) {
        std::lock_guard lock(mutex);
        const bool ok = undo ? session.Undo() : session.Redo();
        SendJson(res, {{"ok", ok}, {"revision", session.revision()}, {"can_undo", session.CanUndo()},
                       {"can_redo", session.CanRedo()}});
      };
    };
    server.Post("/api/undo", undo_redo(true));
    server.Post("/api/redo", undo_redo(false));
    server.Post("/api/save", [this](const httplib::Request&, httplib::Response& res) {
      std::shared_lock lock(mutex);  // reads the session; saves are serialised by save_mutex
      std::lock_guard save_lock(save_mutex);
      if (options.save_path.empty()) return SendError(res, 409, Error{"", 0, "", "no --out path was given"});
      const auto start = std::chrono::steady_clock::now();
      Expected<bool> ok = WriteSegmentation(session.labels(), session.structures(), options.save_path);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      if (!ok) return SendError(res, 500, ok.error());
      SendJson(res, {{"ok", true}, {"path", options.save_path}, {"label_file", LabelDescriptionPath(options.save_path)},
                     {"ms", ms}, {"revision", session.revision()}});
    });
    server.Post("/api/structure", [this](const httplib::Request& req, httplib::Response& res) {
      std::lock_guard lock(mutex);
      Expected<Structure> s = session.ParseStructureRequest(req.body);
      if (!s) return SendError(res, 400, s.error());
      if (Expected<bool> ok = session.SetStructure(*s); !ok) return SendError(res, 400, ok.error());
      SendJson(res, {{"structures", StructuresJson(session.structures())}, {"revision", session.revision()}});
    });
    server.Post("/api/display", [this](const httplib::Request& req, httplib::Response& res) {
      Expected<DisplaySettings> d = ParseDisplayRequest(req.body);
      if (!d) return SendError(res, 400, d.error());
      std::lock_guard lock(mutex);
      display = *d;
      SendJson(res, {{"ok", true}});
    });
  }
};

StudioServer::StudioServer(SegSession& session, StudioOptions options)
    : impl_(std::make_unique<Impl>(session, std::move(options))) {
  impl_->Routes();
}

StudioServer::~StudioServer() { Stop(); }

Expected<int> StudioServer::Bind() {
  const std::string host = "127.0.0.1";  // loopback only, by design
  if (impl_->options.port == 0) {
    impl_->port = impl_->server.bind_to_any_port(host);
    if (impl_->port <= 0) return Error{"", 0, "port", "cannot bind a free port on 127.0.0.1"};
  } else {
    if (!impl_->server.bind_to_port(host, impl_->options.port))
      return Error{"", 0, "port", "cannot bind 127.0.0.1:" + std::to_string(impl_->options.port) +
                                      ": the port is in use (another studio or program listens there); pick another "
                                      "--port, or 0 for a free one"};
    impl_->port = impl_->options.port;
  }
  return impl_->port;
}

void StudioServer::Run() { impl_->server.listen_after_bind(); }

void StudioServer::Stop() {
  if (impl_) impl_->server.stop();
}

}  // namespace jointsynth::studio
