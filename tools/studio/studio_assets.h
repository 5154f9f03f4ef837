#pragma once
// The studio page's files, embedded at build time (tools/studio/embed_assets.cmake).

#include <cstddef>
#include <vector>

namespace jointsynth::studio {

struct Asset {
  const char* path;  // URL path, e.g. "/studio.js"
  const char* mime;
  const unsigned char* data;
  size_t size;
};

const std::vector<Asset>& Assets();

}  // namespace jointsynth::studio
