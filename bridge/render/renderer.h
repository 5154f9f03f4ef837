#pragma once
// Off-screen rendering of triangle meshes with OSMesa (Mesa's llvmpipe on the CPU; no DISPLAY, no
// GPU). Used for the path-of-motion animations and single-pose pictures (docs/method.md#pipeline, docs/method.md#step-loop).
//
// What is drawn:
//   - each body is smooth-shaded with per-vertex normals computed from its mesh (area-weighted face
//     normals), two-sided, under a head light;
//   - a body has an RGBA colour; alpha < 1 makes it semi-transparent, so the contact patch under the
//     moving body stays visible. Only the nearest layer of a transparent body is blended (a depth
//     pre-pass per transparent body), transparent bodies are blended back to front after the opaque
//     ones, so the result does not depend on triangle order;
//   - an optional per-vertex highlight scalar (the contact patch, docs/method.md#contact-area): a triangle is drawn in
//     the highlight colour when all three of its vertices have highlight ≥ 0.5. This matches the
//     patch's own rule (a triangle of the patch has all its vertices in the contact set);
//   - an optional per-vertex heat scalar in [0, 1] (the contact map's penetration): a triangle whose
//     three vertices all have heat > 0 is drawn in HeatRgb of their mean (flat per triangle, like the
//     highlight), over the highlight; with RenderOptions::colour_bar the scale is drawn at the right;
//   - an optional caption in DejaVu Sans Mono through FreeType (bridge/render/caption.h), drawn on
//     the CPU into the image's top-left corner (white on a darkened box), at one pixel size that the
//     caller fixes per animation (it is never shrunk per frame).
//   - an optional orientation triad in the bottom-left corner (RenderOptions::triad): the three
//     anatomical directions as coloured arrows projected by the camera, labelled S, A and M (kTriad*
//     colours), drawn on the CPU after the caption; a direction along the line of sight is a dot.
//   - edges are anti-aliased by multisampling (4 samples by default; 0 turns it off).
//
// Cameras are named views in an anatomical frame given by the caller (world directions superior,
// anterior and medial; they are orthonormalised, superior first). The camera is framed
// automatically on the world bounds of the meshes, or on a given focus box.
//
// Frames. Meshes are in a body frame B and placed by X_WB (world mm). The camera looks at the focus
// box's centre. Images are row-major, row 0 at the top, 4 bytes per pixel (R, G, B, A), A = 255.
//
// Determinism: the same input gives byte-identical pixels (llvmpipe is deterministic). A Renderer
// holds one OSMesa context and must be used by one thread at a time; for parallel rendering give
// every thread its own Renderer. Frames do not depend on how many Renderers exist.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "voxel/base/anatomical_frame.h"
#include "voxel/base/error.h"
#include "voxel/geometry/triangle_mesh.h"

namespace jointsynth {

/// An 8-bit RGBA image, row 0 at the top, pixel (x, y) at rgba[4·(y·width + x)].
struct RgbaImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;  // width·height·4 bytes
  const uint8_t* Pixel(int x, int y) const { return &rgba[4 * (static_cast<size_t>(y) * width + x)]; }
};

/// Named views. The camera sits on the named side of the focus and looks at it:
///   lateral   from −medial,  image up = superior
///   medial    from +medial,  image up = superior
///   anterior  from +anterior, image up = superior
///   posterior from −anterior, image up = superior
///   superior  from +superior, image up = anterior
///   oblique   from (anterior − medial + superior)/√3 (antero-latero-superior), image up = superior
enum class CameraView { kLateral, kMedial, kAnterior, kPosterior, kSuperior, kOblique };

/// "lateral", "medial", "anterior", "posterior", "superior", "oblique" (exact, lower case).
/// Error (field "view") listing the valid names otherwise.
Expected<CameraView> ParseCameraView(std::string_view name);
std::string_view CameraViewName(CameraView view);


enum class Projection { kPerspective, kOrthographic };

/// A resolved camera: world → eye (right-handed, looking down −z) and the projection volume.
struct Camera {
  Eigen::Isometry3d X_EW = Eigen::Isometry3d::Identity();  // world to eye
  Projection projection = Projection::kPerspective;
  double half_height = 1;   // orthographic: half the view height, mm; perspective: tan(fov_y/2)
  double aspect = 1;        // width / height
  double near_mm = 1, far_mm = 1000;
  /// Pixel coordinates (x right, y down, pixel centres at +0.5) of a world point; z = eye depth (mm,
  /// positive in front of the camera).
  Eigen::Vector3d Project(const Eigen::Vector3d& p_W, int width, int height) const;
};

struct CameraOptions {
  CameraView view = CameraView::kOblique;
  AnatomicalFrame anatomy;
  Projection projection = Projection::kPerspective;
  double fov_y_deg = 30;    // perspective only, in (0, 120)
  double margin = 1.08;     // ≥ 1: the focus box's projection fills 1/margin of the smaller side
};

/// Frames `focus_W` (world mm, non-empty) for an image of the given aspect (width/height > 0): the
/// camera looks at the box's centre from the view's direction, at the distance (perspective) or
/// with the half-height (orthographic) at which all 8 corners fit inside the image with `margin`.
/// Error (field "anatomy") when the anatomical directions are zero or (nearly) parallel.
Expected<Camera> FrameCamera(const Eigen::AlignedBox3d& focus_W, double aspect, const CameraOptions& options);

/// One body to draw. The mesh is referenced, not copied, and must outlive the Render call.
struct RenderBody {
  const TriangleMesh* mesh_B = nullptr;                       // body frame, mm; triangles CCW outside
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();     // placement
  Eigen::Vector4f rgba{0.85f, 0.82f, 0.72f, 1.0f};            // components in [0, 1]
  /// Per-vertex highlight scalar (empty: none). Same length as mesh_B->vertices. A triangle whose
  /// three values are all ≥ 0.5 is drawn in `highlight_rgba` (its alpha is ignored; the body's is used).
  std::span<const float> highlight;
  Eigen::Vector4f highlight_rgba{0.90f, 0.15f, 0.10f, 1.0f};
  /// Per-vertex heat in [0, 1] (empty: none). Same length as mesh_B->vertices. A triangle whose three
  /// values are all > 0 is drawn in HeatRgb(mean of the three), whatever its highlight.
  std::span<const float> heat;
};

/// The heat colour scale (sRGB, 8 bits): a sequential ramp from pale yellow (t → 0) through orange
/// and red to dark red (t = 1), monotone in lightness so that it reads in greyscale; t is clamped to
/// [0, 1]. Piecewise linear between five stops at t = 0, ¼, ½, ¾, 1 (kHeatStops).
std::array<uint8_t, 3> HeatRgb(double t);
inline constexpr std::array<std::array<uint8_t, 3>, 5> kHeatStops = {
    {{255, 237, 160}, {253, 174, 76}, {240, 90, 40}, {189, 0, 38}, {100, 0, 30}}};

/// The heat scale drawn at the image's right edge: a vertical bar, t = 1 at its top, with `high` and
/// `low` written beside its ends and `title` above it (each one line of text).
struct ColourBar {
  std::string title, low, high;
};
/// Where the colour bar lies in an image of `width`×`height` (pixels): the bar's box [x0, x1)×[y0, y1),
/// row y0 showing t = 1 and row y1 − 1 t = 0; its labels lie to its left.
struct ColourBarPlacement {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};
ColourBarPlacement ColourBarPlacementFor(int width, int height);

struct RenderOptions {
  CameraOptions camera;
  std::optional<Eigen::AlignedBox3d> focus_W;   // nullopt: the world bounds of all bodies' vertices
  Eigen::Vector4f background{1.0f, 1.0f, 1.0f, 1.0f};
  bool lighting = true;                         // false: every fragment is its flat colour (tests)
  std::string caption;                          // empty: none; '\n' starts a new line
  int caption_px = 0;                           // font size in pixels; 0: DefaultCaptionPixels(height)
  bool triad = false;                           // the anatomical triad in the bottom-left corner
  std::optional<ColourBar> colour_bar;          // the heat scale at the right edge
};

/// The triad's arrow colours (RGB): superior, anterior, medial; none is the contact patch's red.
inline constexpr std::array<std::array<uint8_t, 3>, 3> kTriadRgb = {{{30, 150, 50}, {40, 90, 220}, {200, 40, 200}}};

/// Where the triad is drawn in an image of `width`×`height`: its centre (pixels) and its arrows'
/// length (pixels): length = max(16, min(width, height)/10), the centre 1.6·length + 4 from the left
/// and bottom edges.
struct TriadPlacement {
  int centre_x = 0, centre_y = 0, length_px = 0;
};
TriadPlacement TriadPlacementFor(int width, int height);

struct RenderResult {
  RgbaImage image;
  Camera camera;          // the camera used (for tests and overlays)
  int64_t triangles = 0;  // triangles drawn
};

/// An OSMesa context of a fixed image size. Create once and render many frames. Not copyable.
class Renderer {
 public:
  /// width, height in [1, 8192]; msaa_samples 0 (off) or up to the driver's maximum (clamped).
  /// Error (field "size") when out of range, or (field "renderer") when OSMesa cannot create a
  /// context (the message says why).
  static Expected<std::unique_ptr<Renderer>> Create(int width, int height, int msaa_samples = 4);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  int width() const;
  int height() const;

  /// Draws `bodies` (at least one, each with a mesh; may be empty meshes) and returns the image.
  /// Errors: a highlight or heat of the wrong length (field "highlight", "heat"), a colour outside [0, 1] (field
  /// "rgba"), no vertices at all and no focus box (field "focus"), and the camera's errors.
  Expected<RenderResult> Render(std::span<const RenderBody> bodies, const RenderOptions& options);

 private:
  struct Impl;
  explicit Renderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// What the renderer draws of a mesh: vertices split where the surface has a crease, so that a
/// flat face is shaded with its own normal up to its edges.
struct ShadingMesh {
  std::vector<Eigen::Vector3f> positions;  // in the mesh's frame
  std::vector<Eigen::Vector3f> normals;    // unit length; zero only where no face of non-zero area meets
  std::vector<uint32_t> indices;           // 3 per triangle, the mesh's triangles in the mesh's order
  std::vector<int32_t> source_vertex;      // the mesh vertex each shading vertex came from
};

/// The default crease angle of ShadingNormals: faces meeting at more than 60° are shaded apart.
inline constexpr double kCreaseAngleDeg = 60.0;

/// Per-corner normals with creases. A triangle's corner gets the area-weighted mean normal of the
/// faces of non-zero area around that corner's position (vertices at the same position count as one,
/// so an unwelded mesh is smoothed across its duplicates) whose normal is within `crease_deg` of the
/// triangle's own; a zero-area triangle's corners take the mean of all faces there. Corners with the
/// same normal at the same vertex share one shading vertex. Without creases a flat face next to a
/// 90° edge is shaded with the edge's blended normal: the dark "notch" a concave corner of a
/// marching-cubes surface showed. Pre: indices in range.
ShadingMesh ShadingNormals(const TriangleMesh& mesh, double crease_deg = kCreaseAngleDeg);

}  // namespace jointsynth
