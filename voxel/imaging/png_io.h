#pragma once
// The project's one PNG path (libpng): 8-bit RGB PNGs from RGB or RGBA pixels, written atomically,
// and PNGs read back as RGBA. The renderer's frames (bridge/render/video_writer.h), the slice images
// (voxel/segmentation/slice_display.h) and the studio's slices all go through here.

#include <cstdint>
#include <string>
#include <vector>

#include "voxel/base/error.h"

namespace jointsynth {

/// PNG bytes (colour type RGB, 8 bits, no interlace) of `width`×`height` pixels, row-major from the
/// top, `channels` bytes each: 3 (R, G, B) or 4 (R, G, B, A; the alpha is dropped). compression_level
/// 0..9 (clamped). Pre (demanded): width, height ≥ 1, channels 3 or 4.
std::vector<uint8_t> EncodePngRgb(const uint8_t* pixels, int width, int height, int channels,
                                  int compression_level = 6);

/// EncodePngRgb, written atomically to `path` (temp + rename). Errors name the file.
Expected<bool> WritePngFile(const std::string& path, const uint8_t* pixels, int width, int height, int channels,
                            int compression_level = 6);

struct PngRgba {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;  // width·height·4, row-major from the top
};

/// Any PNG, decoded to 8-bit RGBA. Errors (unreadable, not a PNG, corrupt) name the file.
Expected<PngRgba> ReadPngRgba(const std::string& path);

}  // namespace jointsynth
