#include "voxel/segmentation/slice_display.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "voxel/support/atomic_file.h"
#include "voxel/imaging/png_io.h"

namespace jointsynth {
namespace {

Error DisplayError(std::string field, std::string message) {
  return Error{"", 0, std::move(field), std::move(message)};
}

double Clamp01(double x) { return std::clamp(x, 0.0, 1.0); }

// Fritsch–Carlson monotone cubic Hermite interpolant of one channel.
struct MonotoneCubic {
  std::vector<double> t, y, m;

  MonotoneCubic(const std::vector<ColorMap::ControlPoint>& points, int channel) {
    const size_t n = points.size();
    for (const auto& p : points) {
      t.push_back(p.t);
      y.push_back(p.rgb[channel]);
    }
    std::vector<double> delta(n - 1);
    for (size_t k = 0; k + 1 < n; ++k) delta[k] = (y[k + 1] - y[k]) / (t[k + 1] - t[k]);
    m.assign(n, 0.0);
    m[0] = delta[0];
    m[n - 1] = delta[n - 2];
    for (size_t k = 1; k + 1 < n; ++k)
      m[k] = delta[k - 1] * delta[k] > 0.0 ? 0.5 * (delta[k - 1] + delta[k]) : 0.0;
    for (size_t k = 0; k + 1 < n; ++k) {
      if (delta[k] == 0.0) {
        m[k] = m[k + 1] = 0.0;
        continue;
      }
      const double a = m[k] / delta[k], b = m[k + 1] / delta[k];
      const double r2 = a * a + b * b;
      if (r2 > 9.0) {  // the monotonicity region is the circle of radius 3
        const double tau = 3.0 / std::sqrt(r2);
        m[k] = tau * a * delta[k];
        m[k + 1] = tau * b * delta[k];
      }
    }
  }

  double operator()(double x) const {
    if (x <= t.front()) return y.front();
    if (x >= t.back()) return y.back();
    const size_t k = static_cast<size_t>(std::upper_bound(t.begin(), t.end(), x) - t.begin()) - 1;
    const double h = t[k + 1] - t[k], s = (x - t[k]) / h;
    const double s2 = s * s, s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * y[k] + (s3 - 2 * s2 + s) * h * m[k] + (-2 * s3 + 3 * s2) * y[k + 1] +
           (s3 - s2) * h * m[k + 1];
  }
};

// Per-label colour and α, with a generated colour for labels the table does not list.
struct LabelStyle {
  std::array<float, 3> color{};
  float alpha = 0.0f;
  bool drawn = false;
};

Expected<bool> ValidateRegion(const SliceRegion& r, const SliceRegion& parent, size_t level) {
  const std::string field = "zoom[" + std::to_string(level) + "]";
  if (!(std::isfinite(r.u0) && std::isfinite(r.u1) && std::isfinite(r.v0) && std::isfinite(r.v1)))
    return DisplayError(field, "expected finite numbers");
  if (!(r.u0 < r.u1 && r.v0 < r.v1)) return DisplayError(field, "expected u0 < u1 and v0 < v1");
  constexpr double kTol = 1e-9;
  if (r.u0 < parent.u0 - kTol || r.v0 < parent.v0 - kTol || r.u1 > parent.u1 + kTol ||
      r.v1 > parent.v1 + kTol)
    return DisplayError(field, level == 0 ? "region lies outside the slice"
                                          : "region lies outside the previous magnification");
  return true;
}

/// The slice (nu × nv voxels) magnified by each region of the stack in turn, each checked against
/// the one before.
Expected<SliceRegion> ZoomedRegion(const std::vector<SliceRegion>& zoom_stack, int nu, int nv) {
  SliceRegion region{0, 0, static_cast<double>(nu), static_cast<double>(nv)};
  for (size_t z = 0; z < zoom_stack.size(); ++z) {
    if (Expected<bool> ok = ValidateRegion(zoom_stack[z], region, z); !ok) return ok.error();
    region = zoom_stack[z];
  }
  return region;
}

/// Colour and α by label (65536 entries); only the listed structures are drawn.
Expected<std::vector<LabelStyle>> LabelStyles(const std::vector<Structure>& structures) {
  for (const Structure& s : structures) {
    if (!(s.alpha >= 0.0 && s.alpha <= 1.0))
      return DisplayError("structure " + std::to_string(s.label) + ".alpha", "expected [0, 1]");
  }
  std::vector<LabelStyle> styles(65536);
  for (const Structure& s : structures) {
    styles[s.label] = {{static_cast<float>(s.color_rgb[0]), static_cast<float>(s.color_rgb[1]),
                        static_cast<float>(s.color_rgb[2])},
                       static_cast<float>(s.alpha), true};
  }
  return styles;
}

// The colour map as a table over t (4096 entries: finer than 8-bit output needs).
constexpr int kLut = 4096;
std::vector<std::array<float, 3>> ColorTable(const ColorMap& map) {
  std::vector<std::array<float, 3>> lut(kLut);
  const bool spline = map.kind == ColorMap::Kind::kSpline;
  std::vector<MonotoneCubic> channels;
  if (spline)
    for (int c = 0; c < 3; ++c) channels.emplace_back(map.points, c);
  for (int n = 0; n < kLut; ++n) {
    const double t = static_cast<double>(n) / (kLut - 1);
    for (int c = 0; c < 3; ++c)
      lut[n][c] = static_cast<float>(spline ? Clamp01(channels[c](t)) : Clamp01(map.start[c] + map.rate[c] * t));
  }
  return lut;
}

/// Fills `out` (its size set) with the region's pixels, sampling `colors` (the voxels ua … ub × va …
/// vb, row by row) at each pixel centre: the voxel's colour, or bilinear between voxel centres.
void ShadePixels(const std::vector<std::array<float, 3>>& colors, int ua, int ub, int va, int vb,
                 const SliceRegion& region, Shading shading, RgbImage& out) {
  const int cw = ub - ua + 1;
  const double du = (region.u1 - region.u0) / out.width, dv = (region.v1 - region.v0) / out.height;
  const auto color_at = [&](int u, int v) -> const std::array<float, 3>& {
    u = std::clamp(u, ua, ub);
    v = std::clamp(v, va, vb);
    return colors[static_cast<size_t>(v - va) * cw + (u - ua)];
  };
  for (int y = 0; y < out.height; ++y) {
    const double v = region.v0 + (y + 0.5) * dv;
    for (int x = 0; x < out.width; ++x) {
      const double u = region.u0 + (x + 0.5) * du;
      std::array<float, 3> c;
      if (shading == Shading::kConstant) {
        c = color_at(static_cast<int>(std::floor(u)), static_cast<int>(std::floor(v)));
      } else {
        // Voxel centres sit at u + ½; interpolate between the four around (u, v).
        const double uc = u - 0.5, vc = v - 0.5;
        const int u0 = static_cast<int>(std::floor(uc)), v0 = static_cast<int>(std::floor(vc));
        const float fu = static_cast<float>(uc - u0), fv = static_cast<float>(vc - v0);
        const auto& c00 = color_at(u0, v0);
        const auto& c10 = color_at(u0 + 1, v0);
        const auto& c01 = color_at(u0, v0 + 1);
        const auto& c11 = color_at(u0 + 1, v0 + 1);
        for (int k = 0; k < 3; ++k)
          c[k] = (c00[k] * (1 - fu) + c10[k] * fu) * (1 - fv) + (c01[k] * (1 - fu) + c11[k] * fu) * fv;
      }
      uint8_t* p = &out.rgb[3 * (static_cast<size_t>(y) * out.width + x)];
      for (int k = 0; k < 3; ++k)
        p[k] = static_cast<uint8_t>(std::lround(std::clamp(c[k], 0.0f, 1.0f) * 255.0f));
    }
  }
}

}  // namespace

SliceAxes AxesOf(SlicePlane plane) {
  switch (plane) {
    case SlicePlane::kSagittal: return {0, 1, 2, true};
    case SlicePlane::kCoronal: return {1, 0, 2, true};
    case SlicePlane::kAxial: return {2, 0, 1, false};
    case SlicePlane::kVolume: break;
  }
  JOINTSYNTH_DEMAND(plane != SlicePlane::kVolume);
  return {};
}

Eigen::Vector2i SliceSize(const ImageGeometry& g, SlicePlane plane) {
  const SliceAxes a = AxesOf(plane);
  return {g.dims[a.u], g.dims[a.v]};
}

Eigen::Vector2d SlicePixel_mm(const ImageGeometry& g, SlicePlane plane) {
  const SliceAxes a = AxesOf(plane);
  return {g.spacing_mm[a.u], g.spacing_mm[a.v]};
}

int SliceCount(const ImageGeometry& g, SlicePlane plane) { return g.dims[AxesOf(plane).fixed]; }

Eigen::Vector3i SliceToIndex(const ImageGeometry& g, SlicePlane plane, int index, int u, int v) {
  const SliceAxes a = AxesOf(plane);
  Eigen::Vector3i ijk;
  ijk[a.fixed] = index;
  ijk[a.u] = u;
  ijk[a.v] = a.flip_v ? g.dims[a.v] - 1 - v : v;
  return ijk;
}

Expected<bool> ValidateColorMap(const ColorMap& map) {
  for (int c = 0; c < 3; ++c)
    if (!std::isfinite(map.start[c]) || !std::isfinite(map.rate[c]))
      return DisplayError("colormap", "ramp start and rate must be finite");
  if (map.kind == ColorMap::Kind::kSpline) {
    if (map.points.size() < 2)
      return DisplayError("colormap.points", "a spline needs at least 2 control points, got " +
                                                 std::to_string(map.points.size()));
    for (size_t k = 0; k < map.points.size(); ++k) {
      const auto& p = map.points[k];
      const std::string field = "colormap.points[" + std::to_string(k) + "]";
      if (!(p.t >= 0.0 && p.t <= 1.0)) return DisplayError(field, "t must lie in [0, 1]");
      if (k > 0 && !(p.t > map.points[k - 1].t))
        return DisplayError(field, "t must increase strictly from point to point");
      for (double x : p.rgb)
        if (!(x >= 0.0 && x <= 1.0)) return DisplayError(field, "colour components must lie in [0, 1]");
    }
  }
  return true;
}

namespace {
// Comma-separated finite numbers; false on anything else.
bool ParseNumbers(const std::string& text, std::vector<double>* out) {
  out->clear();
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t comma = std::min(text.find(',', pos), text.size());
    const std::string item = text.substr(pos, comma - pos);
    if (item.empty()) return false;
    size_t used = 0;
    double x = 0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      return false;
    }
    if (used != item.size() || !std::isfinite(x)) return false;
    out->push_back(x);
    pos = comma + 1;
  }
  return true;
}
}  // namespace

Expected<ColorMap> ParseColorMap(const std::string& text) {
  ColorMap m;
  if (text == "grey" || text == "gray") return m;
  if (text == "hot") {
    m.start = {0.0, -1.0, -2.0};
    m.rate = {3.0, 3.0, 3.0};
    return m;
  }
  std::vector<double> v;
  if (text.rfind("ramp:", 0) == 0) {
    if (!ParseNumbers(text.substr(5), &v) || v.size() != 6)
      return DisplayError("colormap", "expected ramp:sr,rr,sg,rg,sb,rb (6 numbers), got '" + text + "'");
    m.start = {v[0], v[2], v[4]};
    m.rate = {v[1], v[3], v[5]};
    return m;
  }
  if (text.rfind("spline:", 0) == 0) {
    m.kind = ColorMap::Kind::kSpline;
    std::string rest = text.substr(7);
    size_t pos = 0;
    while (pos <= rest.size()) {
      const size_t semi = std::min(rest.find(';', pos), rest.size());
      if (!ParseNumbers(rest.substr(pos, semi - pos), &v) || v.size() != 4)
        return DisplayError("colormap", "expected spline:t,r,g,b;t,r,g,b;... , got '" + text + "'");
      m.points.push_back({v[0], {v[1], v[2], v[3]}});
      pos = semi + 1;
    }
    if (Expected<bool> ok = ValidateColorMap(m); !ok) return ok.error();
    return m;
  }
  return DisplayError("colormap", "unknown colour map '" + text + "' (expected grey, hot, ramp:..., spline:...)");
}

std::array<double, 3> EvaluateColorMap(const ColorMap& map, double t) {
  std::array<double, 3> out{};
  if (map.kind == ColorMap::Kind::kRamp) {
    for (int c = 0; c < 3; ++c) out[c] = Clamp01(map.start[c] + map.rate[c] * t);
    return out;
  }
  JOINTSYNTH_DEMAND(map.points.size() >= 2);
  for (int c = 0; c < 3; ++c) out[c] = Clamp01(MonotoneCubic(map.points, c)(t));
  return out;
}

std::array<double, 2> IntensityRange(const ScalarImage& image) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const float x : image.data) {
    if (!std::isfinite(x)) continue;
    lo = std::min<double>(lo, x);
    hi = std::max<double>(hi, x);
  }
  if (lo > hi) return {0.0, 0.0};
  return {lo, hi};
}

std::array<double, 3> RgbToHsv(const std::array<double, 3>& rgb) {
  const double r = rgb[0], g = rgb[1], b = rgb[2];
  const double mx = std::max({r, g, b}), mn = std::min({r, g, b}), d = mx - mn;
  double h = 0.0;
  if (d > 0.0) {
    if (mx == r) h = std::fmod((g - b) / d + 6.0, 6.0);
    else if (mx == g) h = (b - r) / d + 2.0;
    else h = (r - g) / d + 4.0;
    h /= 6.0;
  }
  return {h, mx > 0.0 ? d / mx : 0.0, mx};
}

std::array<double, 3> HsvToRgb(const std::array<double, 3>& hsv) {
  const double h6 = std::fmod(hsv[0] * 6.0, 6.0), s = hsv[1], v = hsv[2];
  const int sector = static_cast<int>(std::floor(h6));
  const double f = h6 - sector, p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (sector) {
    case 0: return {v, t, p};
    case 1: return {q, v, p};
    case 2: return {p, v, t};
    case 3: return {p, q, v};
    case 4: return {t, p, v};
    default: return {v, p, q};
  }
}

Expected<RgbImage> RenderSlice(const ScalarImage& image, const LabelImage* labels,
                               const SliceRenderOptions& o) {
  return RenderSlice(image, labels, o, IntensityRange(image));
}

Expected<RgbImage> RenderSlice(const ScalarImage& image, const LabelImage* labels,
                               const SliceRenderOptions& o, std::array<double, 2> range) {
  const ImageGeometry& g = image.geometry;
  if (o.plane == SlicePlane::kVolume) return DisplayError("plane", "expected sagittal, coronal or axial");
  if (labels && (labels->geometry.dims != g.dims || labels->data.size() != image.data.size()))
    return DisplayError("labels", "label map and image differ in size");
  const int count = SliceCount(g, o.plane);
  if (o.index < 0 || o.index >= count)
    return DisplayError("index", "slice " + std::to_string(o.index) + " is outside [0, " +
                                     std::to_string(count - 1) + "]");
  if (Expected<bool> ok = ValidateColorMap(o.colormap); !ok) return ok.error();
  if (o.width_px < 1 || o.width_px > 8192)
    return DisplayError("width", "expected 1 … 8192 pixels, got " + std::to_string(o.width_px));
  if (!(o.highlight_gain >= 0.0 && o.highlight_gain <= 1.0))
    return DisplayError("highlight_gain", "expected a number in [0, 1]");
  double lo = range[0], hi = range[1];
  if (!o.auto_window) {
    lo = o.window_lo;
    hi = o.window_hi;
    if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi))
      return DisplayError("window", "expected finite lo < hi");
  }
  if (!(hi > lo)) hi = lo + 1.0;  // a constant image: everything maps to t = 0

  const Eigen::Vector2i size = SliceSize(g, o.plane);
  const int nu = size.x(), nv = size.y();
  Expected<SliceRegion> zoomed = ZoomedRegion(o.zoom_stack, nu, nv);
  if (!zoomed) return zoomed.error();
  const SliceRegion region = *zoomed;
  Expected<std::vector<LabelStyle>> label_styles = LabelStyles(o.structures);
  if (!label_styles) return label_styles.error();
  const std::vector<LabelStyle>& styles = *label_styles;
  const std::vector<std::array<float, 3>> lut = ColorTable(o.colormap);

  // Colours of the voxels the region touches (one more on each side for bilinear shading).
  const int ua = std::max(0, static_cast<int>(std::floor(region.u0)) - 1);
  const int ub = std::min(nu - 1, static_cast<int>(std::ceil(region.u1)));
  const int va = std::max(0, static_cast<int>(std::floor(region.v0)) - 1);
  const int vb = std::min(nv - 1, static_cast<int>(std::ceil(region.v1)));
  const int cw = ub - ua + 1, ch = vb - va + 1;
  std::vector<std::array<float, 3>> colors(static_cast<size_t>(cw) * ch);
  const double scale = (kLut - 1) / (hi - lo);
  for (int v = va; v <= vb; ++v) {
    for (int u = ua; u <= ub; ++u) {
      const Eigen::Vector3i ijk = SliceToIndex(g, o.plane, o.index, u, v);
      const int64_t idx = g.LinearIndex(ijk.x(), ijk.y(), ijk.z());
      const float x = image.data[idx];
      const double tl = std::isfinite(x) ? std::clamp((x - lo) * scale, 0.0, kLut - 1.0) : 0.0;
      std::array<float, 3> c = lut[static_cast<int>(tl + 0.5)];
      if (labels) {
        const uint16_t l = labels->data[idx];
        const LabelStyle& s = styles[l];
        if (l != 0 && s.drawn) {
          for (int k = 0; k < 3; ++k) c[k] = c[k] * (1.0f - s.alpha) + s.color[k] * s.alpha;
          if (l == o.highlight_label) {
            std::array<double, 3> hsv = RgbToHsv({c[0], c[1], c[2]});
            hsv[2] += o.highlight_gain * (1.0 - hsv[2]);
            const std::array<double, 3> rgb = HsvToRgb(hsv);
            for (int k = 0; k < 3; ++k) c[k] = static_cast<float>(rgb[k]);
          }
        }
      }
      colors[static_cast<size_t>(v - va) * cw + (u - ua)] = c;
    }
  }

  const Eigen::Vector2d pixel_mm = SlicePixel_mm(g, o.plane);
  const double w_mm = (region.u1 - region.u0) * pixel_mm.x();
  const double h_mm = (region.v1 - region.v0) * pixel_mm.y();
  RgbImage out;
  out.width = o.width_px;
  out.height = std::clamp(static_cast<int>(std::lround(o.width_px * h_mm / w_mm)), 1, 8192);
  out.rgb.resize(static_cast<size_t>(out.width) * out.height * 3);
  ShadePixels(colors, ua, ub, va, vb, region, o.shading, out);
  return out;
}

std::vector<uint8_t> EncodePng(const RgbImage& image, int compression_level) {
  JOINTSYNTH_DEMAND(image.width > 0 && image.height > 0 &&
                    image.rgb.size() == static_cast<size_t>(image.width) * image.height * 3);
  return EncodePngRgb(image.rgb.data(), image.width, image.height, 3, compression_level);
}

Expected<bool> WritePng(const std::string& path, const RgbImage& image) {
  JOINTSYNTH_DEMAND(image.width > 0 && image.height > 0 &&
                    image.rgb.size() == static_cast<size_t>(image.width) * image.height * 3);
  return WritePngFile(path, image.rgb.data(), image.width, image.height, 3);
}

}  // namespace jointsynth
