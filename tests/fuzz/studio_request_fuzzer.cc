// The studio's request parsing (voxel/segmentation/seg_session.h: the JSON bodies of POST /api/op,
// /api/structure and /api/display, and GET /api/slice's query), as tools/studio/studio_server.cc
// calls it, on a fresh session over a small synthetic volume. The first byte picks the endpoint;
// the rest is the body (for /api/slice: `key=value&key=value`, already URL-decoded).
// A parsed op is applied and undone: undo must restore the label map exactly. A parsed slice
// request is rendered when its width is small.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tests/fuzz/fuzz_check.h"
#include "voxel/segmentation/seg_session.h"

namespace {

using namespace jointsynth;

ScalarImage Volume() {
  ScalarImage image;
  image.geometry.dims = {9, 7, 5};
  image.geometry.spacing_mm = {0.5, 0.75, 1.0};
  image.data.resize(static_cast<size_t>(image.geometry.size()));
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 7; ++j)
      for (int i = 0; i < 9; ++i) image.at(i, j, k) = static_cast<float>((i * 37 + j * 11 + k * 5) % 23) * 10.0f;
  return image;
}

std::vector<std::pair<std::string, std::string>> Query(std::string_view text) {
  std::vector<std::pair<std::string, std::string>> params;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t amp = text.find('&', pos);
    if (amp == std::string_view::npos) amp = text.size();
    const std::string_view item = text.substr(pos, amp - pos);
    const size_t eq = item.find('=');
    if (eq == std::string_view::npos)
      params.emplace_back(std::string(item), "");
    else
      params.emplace_back(std::string(item.substr(0, eq)), std::string(item.substr(eq + 1)));
    pos = amp + 1;
  }
  return params;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string_view body(reinterpret_cast<const char*>(data) + 1, size - 1);
  static const ScalarImage image = Volume();
  LabelImage labels;
  labels.geometry = image.geometry;
  labels.data.assign(image.data.size(), 0);
  SegSession session(image, labels, DefaultStructures());
  switch (data[0] % 4) {
    case 0: {  // POST /api/op
      const Expected<SegmentationOp> op = session.ParseOpRequest(body);
      if (!op.ok()) break;
      const Expected<SegmentationResult> result = session.Apply(*op);
      if (!result.ok()) {
        JOINTSYNTH_FUZZ_CHECK(session.labels().data == labels.data, "a failed op changes nothing");
        break;
      }
      JOINTSYNTH_FUZZ_CHECK(session.Undo(), "an applied op can be undone");
      JOINTSYNTH_FUZZ_CHECK(session.labels().data == labels.data, "undo restores the label map");
      break;
    }
    case 1: {  // POST /api/structure
      const Expected<Structure> s = session.ParseStructureRequest(body);
      if (s.ok()) (void)session.SetStructure(*s);
      break;
    }
    case 2: {  // POST /api/display
      (void)ParseDisplayRequest(body);
      break;
    }
    default: {  // GET /api/slice
      const Expected<SliceRequest> q = ParseSliceQuery(Query(body), image.geometry);
      if (!q.ok() || q->width_px > 64) break;
      SliceRenderOptions o;
      o.plane = q->plane;
      o.index = q->index;
      o.width_px = q->width_px;
      o.zoom_stack = q->zoom;
      o.structures = session.structures();
      (void)RenderSlice(session.image(), &session.labels(), o, {0.0, 220.0});
      break;
    }
  }
  return 0;
}
