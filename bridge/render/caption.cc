// See caption.h. FreeType: one FT_Library and one FT_Face for the process, loaded on first use.
#include "bridge/render/caption.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cstdlib>
#include <mutex>
#include <vector>

namespace jointsynth {
namespace {

struct Font {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  std::string path;
  std::string error;  // why it could not be loaded (empty: loaded)
};

std::mutex g_font_mutex;

// Called with g_font_mutex held.
Font& LoadedFont() {
  static Font font = [] {
    Font f;
    const char* env = std::getenv("JOINTSYNTH_CAPTION_FONT");
    f.path = env && *env ? env : JOINTSYNTH_DEFAULT_CAPTION_FONT;
    if (FT_Init_FreeType(&f.library) != 0) {
      f.error = "FreeType could not be initialised";
      return f;
    }
    if (FT_New_Face(f.library, f.path.c_str(), 0, &f.face) != 0)
      f.error = "cannot load the caption font (install fonts-dejavu-core, or set JOINTSYNTH_CAPTION_FONT)";
    return f;
  }();
  return font;
}

Error FontError(const Font& font) { return Error{font.path, 0, "font", font.error}; }

// Decodes UTF-8 leniently: a malformed byte becomes U+FFFD.
std::vector<char32_t> Decode(std::string_view text) {
  std::vector<char32_t> out;
  for (size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    int extra = c < 0x80 ? 0 : (c >> 5) == 6 ? 1 : (c >> 4) == 14 ? 2 : (c >> 3) == 30 ? 3 : -1;
    if (extra < 0 || (extra > 0 && i + extra >= text.size())) {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    char32_t cp = extra == 0 ? c : (c & (0x3F >> extra));
    bool ok = true;
    for (int k = 1; k <= extra; ++k) {
      const unsigned char d = static_cast<unsigned char>(text[i + k]);
      ok = ok && (d >> 6) == 2;
      cp = (cp << 6) | (d & 0x3F);
    }
    out.push_back(ok ? cp : 0xFFFD);
    i += ok ? extra + 1 : 1;
  }
  return out;
}

struct Layout {
  int line_height = 0, ascender = 0, advance = 0, pad = 0;
  int box_w = 0, box_h = 0;
};

// With g_font_mutex held and the face loaded.
Layout Measure(FT_Face face, const std::vector<char32_t>& text, int pixels) {
  FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(pixels));
  Layout l;
  l.line_height = static_cast<int>((face->size->metrics.height + 63) >> 6);
  l.ascender = static_cast<int>((face->size->metrics.ascender + 63) >> 6);
  FT_Load_Char(face, 'M', FT_LOAD_DEFAULT);
  l.advance = static_cast<int>((face->glyph->advance.x + 63) >> 6);  // monospaced
  l.pad = std::max(2, pixels / 4);
  int lines = 1, columns = 0, col = 0;
  for (char32_t c : text) {
    if (c == U'\n') {
      ++lines;
      col = 0;
      continue;
    }
    columns = std::max(columns, ++col);
  }
  l.box_w = columns * l.advance + 2 * l.pad;
  l.box_h = lines * l.line_height + 2 * l.pad;
  return l;
}

}  // namespace

int DefaultCaptionPixels(int image_height) { return std::clamp((image_height + 15) / 30, 12, 32); }

Expected<std::pair<int, int>> CaptionBoxSize(std::string_view text, int pixels) {
  JOINTSYNTH_DEMAND(pixels >= 1);
  std::lock_guard<std::mutex> lock(g_font_mutex);
  Font& font = LoadedFont();
  if (!font.error.empty()) return FontError(font);
  const Layout l = Measure(font.face, Decode(text), pixels);
  return std::pair{l.box_w, l.box_h};
}

Expected<int> CaptionPixelSize(std::span<const std::string> captions, int image_width, int preferred) {
  int size = std::max(preferred, 8);
  for (; size > 8; --size) {
    bool fits = true;
    for (const std::string& c : captions) {
      Expected<std::pair<int, int>> box = CaptionBoxSize(c, size);
      if (!box.ok()) return box.error();
      if (box->first + 8 > image_width) {
        fits = false;
        break;
      }
    }
    if (fits) break;
  }
  return size;
}

Expected<bool> DrawCaption(RgbaImage& image, std::string_view text, int x, int y, int pixels) {
  JOINTSYNTH_DEMAND(pixels >= 1);
  if (text.empty()) return true;
  std::lock_guard<std::mutex> lock(g_font_mutex);
  Font& font = LoadedFont();
  if (!font.error.empty()) return FontError(font);
  const std::vector<char32_t> codes = Decode(text);
  const Layout l = Measure(font.face, codes, pixels);
  const auto pixel = [&](int px, int py) -> uint8_t* {
    if (px < 0 || py < 0 || px >= image.width || py >= image.height) return nullptr;
    return &image.rgba[4 * (static_cast<size_t>(py) * image.width + px)];
  };
  for (int py = y; py < y + l.box_h; ++py)
    for (int px = x; px < x + l.box_w; ++px)
      if (uint8_t* p = pixel(px, py))
        for (int k = 0; k < 3; ++k) p[k] = static_cast<uint8_t>(p[k] * 35 / 100);
  int line = 0, col = 0;
  for (char32_t c : codes) {
    if (c == U'\n') {
      ++line;
      col = 0;
      continue;
    }
    const int pen_x = x + l.pad + col * l.advance, baseline = y + l.pad + line * l.line_height + l.ascender;
    ++col;
    if (FT_Load_Char(font.face, c, FT_LOAD_RENDER) != 0) continue;
    const FT_GlyphSlot g = font.face->glyph;
    const FT_Bitmap& bm = g->bitmap;
    for (unsigned row = 0; row < bm.rows; ++row)
      for (unsigned column = 0; column < bm.width; ++column) {
        const unsigned coverage = bm.buffer[row * bm.pitch + column];
        if (coverage == 0) continue;
        uint8_t* p = pixel(pen_x + g->bitmap_left + static_cast<int>(column), baseline - g->bitmap_top + static_cast<int>(row));
        if (!p) continue;
        for (int k = 0; k < 3; ++k) p[k] = static_cast<uint8_t>((p[k] * (255 - coverage) + 255 * coverage + 127) / 255);
      }
  }
  return true;
}

}  // namespace jointsynth
