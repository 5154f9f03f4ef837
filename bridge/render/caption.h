#pragma once
// Image captions in a real font: DejaVu Sans Mono (Debian's fonts-dejavu-core) rasterised by
// FreeType, anti-aliased, white on a darkened box. Monospaced, so that an animation's captions,
// which differ only in their numbers, keep their layout from frame to frame.
//
// One size per animation: the caller picks the pixel size once (CaptionPixelSize over every frame's
// caption) and draws every frame at it, so the caption never changes size between frames.
//
// The font file is found at JOINTSYNTH_CAPTION_FONT (the environment variable, for other systems),
// else at the path CMake found at configure time. Thread-safe (one FreeType face behind a mutex).

#include <span>
#include <string>
#include <string_view>

#include "bridge/render/renderer.h"
#include "voxel/base/error.h"

namespace jointsynth {

/// The default caption size for an image height: about a 30th of it, within [12, 32] px.
int DefaultCaptionPixels(int image_height);

/// The width and height in pixels of the box DrawCaption draws for `text` at `pixels` ('\n' starts a
/// line). Errors: the font cannot be loaded (field "font", naming the file).
Expected<std::pair<int, int>> CaptionBoxSize(std::string_view text, int pixels);

/// The largest size ≤ `preferred` (and ≥ 8) at which every caption's box fits `image_width` with a
/// 4-px margin on each side; 8 when none fits. One size for all the frames of an animation.
Expected<int> CaptionPixelSize(std::span<const std::string> captions, int image_width, int preferred);

/// Draws `text` with its box's top-left at (x, y): the box darkens the pixels under it to 35 %, the
/// glyphs are blended in white by their coverage. Clipped at the image border. Characters the font
/// lacks are drawn as the font's missing-glyph box. Errors: as CaptionBoxSize.
Expected<bool> DrawCaption(RgbaImage& image, std::string_view text, int x, int y, int pixels);

}  // namespace jointsynth
