#pragma once
// The segmentation studio's HTTP layer (cpp-httplib): a thin shell over SegSession
// (voxel/segmentation/seg_session.h), which holds the state and validates every request.
//
// Security: binds 127.0.0.1 only. Requests whose Host header is not 127.0.0.1:PORT or localhost:PORT
// get 403 (DNS rebinding), so do POSTs with a foreign Origin; POST bodies must be application/json
// (a cross-site form cannot send that without a CORS preflight, which is never granted) and at most
// max_body_bytes (413). Only the embedded page assets and the API below are served; anything else is
// 404. Bad JSON or out-of-range values give 400 with {"error": "field: message"}.
//
//   GET  /, /studio.js, /studio.css       the page (embedded at build time, tools/studio/web)
//   GET  /api/info                        dims, spacing, slice sizes, structures, intensity range, …
//   GET  /api/slice?plane=&index=&width=[&region=u0,v0,u1,v1]   the rendered slice (PNG)
//   GET  /api/stats                       voxels per label
//   POST /api/op        {tool, plane, structure, seed | view+slice+u+v, params}  → result JSON
//   POST /api/undo, /api/redo, /api/save  → {"ok": …, "revision": …}
//   POST /api/structure {label, name?, color?, alpha?}
//   POST /api/display   DisplaySettings JSON (voxel/segmentation/seg_session.h)

#include <cstddef>
#include <functional>
#include <memory>
#include <string>

#include "voxel/base/error.h"
#include "voxel/segmentation/seg_session.h"

namespace jointsynth::studio {

struct StudioOptions {
  int port = 0;                       // 0: the OS picks a free port
  std::string save_path;              // where POST /api/save writes the label map (segmentation_io.h)
  size_t max_body_bytes = 64 * 1024;  // larger POST bodies get 413
  // Called by every GET /api/slice while it holds the session (shared, as every slice does) just
  // before it renders; empty: nothing. Tests use it to see how many slices render at once.
  std::function<void()> before_render{};
};

class StudioServer {
 public:
  /// The session must outlive the server.
  StudioServer(SegSession& session, StudioOptions options);
  ~StudioServer();
  StudioServer(const StudioServer&) = delete;
  StudioServer& operator=(const StudioServer&) = delete;

  /// Binds 127.0.0.1:options.port; returns the bound port, or an Error when the port is taken.
  Expected<int> Bind();
  /// Serves until Stop() is called (from another thread or a signal handler thread). Pre: Bind().
  void Run();
  void Stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace jointsynth::studio
