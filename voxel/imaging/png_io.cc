#include "voxel/imaging/png_io.h"

#include <png.h>

#include <algorithm>
#include <csetjmp>
#include <cstring>
#include <string_view>

#include "voxel/support/atomic_file.h"
#include "voxel/base/demand.h"

namespace jointsynth {
namespace {

void Append(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}

// libpng reports failure by longjmp: setjmp lives in a function whose locals it cannot clobber.
bool Encode(png_structp png, png_infop info, const std::vector<png_bytep>& rows, int width, int height, int level) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_compression_level(png, level);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (png_bytep row : rows) png_write_row(png, row);
  png_write_end(png, nullptr);
  return true;
}

}  // namespace

std::vector<uint8_t> EncodePngRgb(const uint8_t* pixels, int width, int height, int channels, int compression_level) {
  JOINTSYNTH_DEMAND(pixels != nullptr && width > 0 && height > 0 && (channels == 3 || channels == 4));
  const size_t n = static_cast<size_t>(width) * height;
  std::vector<uint8_t> rgb;
  if (channels == 4) {
    rgb.resize(3 * n);
    for (size_t i = 0; i < n; ++i) std::memcpy(&rgb[3 * i], &pixels[4 * i], 3);
  }
  const uint8_t* source = channels == 4 ? rgb.data() : pixels;
  std::vector<png_bytep> rows(height);
  for (int y = 0; y < height; ++y) rows[y] = const_cast<png_bytep>(&source[3 * static_cast<size_t>(y) * width]);
  std::vector<uint8_t> bytes;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  JOINTSYNTH_DEMAND(png != nullptr);
  png_infop info = png_create_info_struct(png);
  JOINTSYNTH_DEMAND(info != nullptr);
  png_set_write_fn(png, &bytes, Append, nullptr);
  const bool ok = Encode(png, info, rows, width, height, std::clamp(compression_level, 0, 9));
  png_destroy_write_struct(&png, &info);
  JOINTSYNTH_DEMAND(ok && "libpng failed while encoding to memory");  // only when out of memory
  return bytes;
}

Expected<bool> WritePngFile(const std::string& path, const uint8_t* pixels, int width, int height, int channels,
                            int compression_level) {
  const std::vector<uint8_t> bytes = EncodePngRgb(pixels, width, height, channels, compression_level);
  return WriteFileAtomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

Expected<PngRgba> ReadPngRgba(const std::string& path) {
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str()))
    return Error{path, 0, "", std::string("cannot read PNG: ") + img.message};
  img.format = PNG_FORMAT_RGBA;
  PngRgba out;
  out.width = static_cast<int>(img.width);
  out.height = static_cast<int>(img.height);
  out.rgba.resize(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, out.rgba.data(), 0, nullptr)) {
    const std::string message = img.message;
    png_image_free(&img);
    return Error{path, 0, "", "cannot decode PNG: " + message};
  }
  return out;
}

}  // namespace jointsynth
