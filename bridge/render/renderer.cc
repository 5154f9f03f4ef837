// OSMesa renderer. See renderer.h for what is drawn. Implementation notes:
//   - A 3.3 core context renders into our own framebuffer objects (multisampled colour + depth,
//     resolved into a single-sample FBO, then read back with glReadPixels); OSMesa's own buffer is
//     only there to make the context current.
//   - Meshes are drawn indexed (shared vertices are shaded once), with vertices split at creases
//     sharper than 60° (ShadingNormals), so that flat faces shade flat up to their edges. The
//     highlight is a per-triangle flag, and the heat one RGBA colour per triangle (four R8 texels,
//     drawn by a second program), in a texture buffer looked up with gl_PrimitiveID, so they are
//     constant over a triangle (the patch's per-triangle rule) while
//     normals stay smooth.
//   - The caption is drawn on the CPU after read-back, with FreeType (bridge/render/caption.h), and
//     so are the triad (thick lines rasterised as discs along the arrow, labels with DrawCaption) and
//     the colour bar.
#include "bridge/render/renderer.h"
#include "voxel/support/format.h"

#include "bridge/render/caption.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

#include "bridge/render/shared_library.h"

namespace jointsynth {
namespace {

// OSMesa and the OpenGL entry points this file calls, resolved from libOSMesa on the first
// Renderer::Create (bridge/render/shared_library.h: linked normally, OSMesa and the LLVM it pulls in
// cost every process 52 ms at start-up, rendering or not). The drawing code calls them as
// osmesa->glClear(…): the header's declarations are only used for their types.
#define JOINTSYNTH_OSMESA_FUNCTIONS(X) \
  X(OSMesaCreateContextAttribs) \
  X(OSMesaDestroyContext) \
  X(OSMesaMakeCurrent) \
  X(glActiveTexture) \
  X(glAttachShader) \
  X(glBindBuffer) \
  X(glBindFramebuffer) \
  X(glBindRenderbuffer) \
  X(glBindTexture) \
  X(glBindVertexArray) \
  X(glBlendFuncSeparate) \
  X(glBlitFramebuffer) \
  X(glBufferData) \
  X(glCheckFramebufferStatus) \
  X(glClear) \
  X(glClearColor) \
  X(glClearDepth) \
  X(glColorMask) \
  X(glCompileShader) \
  X(glCreateProgram) \
  X(glCreateShader) \
  X(glDeleteBuffers) \
  X(glDeleteFramebuffers) \
  X(glDeleteProgram) \
  X(glDeleteRenderbuffers) \
  X(glDeleteShader) \
  X(glDeleteTextures) \
  X(glDeleteVertexArrays) \
  X(glDepthFunc) \
  X(glDepthMask) \
  X(glDisable) \
  X(glDrawElements) \
  X(glEnable) \
  X(glEnableVertexAttribArray) \
  X(glFramebufferRenderbuffer) \
  X(glGenBuffers) \
  X(glGenFramebuffers) \
  X(glGenRenderbuffers) \
  X(glGenTextures) \
  X(glGenVertexArrays) \
  X(glGetError) \
  X(glGetIntegerv) \
  X(glGetProgramiv) \
  X(glGetShaderInfoLog) \
  X(glGetShaderiv) \
  X(glGetUniformLocation) \
  X(glLinkProgram) \
  X(glPixelStorei) \
  X(glReadPixels) \
  X(glRenderbufferStorageMultisample) \
  X(glShaderSource) \
  X(glTexBuffer) \
  X(glUniform1i) \
  X(glUniform3f) \
  X(glUniform4f) \
  X(glUniformMatrix3fv) \
  X(glUniformMatrix4fv) \
  X(glUseProgram) \
  X(glVertexAttribPointer) \
  X(glViewport)

struct OsmesaApi {
  JOINTSYNTH_OSMESA_FUNCTIONS(JOINTSYNTH_SHARED_FIELD)
};

const OsmesaApi* osmesa = nullptr;  // set once, by LoadOsmesa, before any call through it

// Loads libOSMesa and every entry point once per process (thread-safe: a function-local static).
Expected<const OsmesaApi*> LoadOsmesa() {
  static const Expected<const OsmesaApi*> loaded = []() -> Expected<const OsmesaApi*> {
    static OsmesaApi api;
    const Expected<SharedLibraries> opened = OpenSharedLibraries({JOINTSYNTH_OSMESA_SONAME}, "the renderer (OSMesa)");
    if (!opened.ok()) return opened.error();
    const SharedLibraries& libraries = *opened;
    JOINTSYNTH_OSMESA_FUNCTIONS(JOINTSYNTH_SHARED_RESOLVE)
    osmesa = &api;
    return &api;
  }();
  return loaded;
}

constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position_B;
layout(location = 1) in vec3 normal_B;
uniform mat4 X_EB;        // body to eye
uniform mat3 R_EB;        // rotation part (rigid placement: the normal matrix)
uniform mat4 projection;
out vec3 position_E;
out vec3 normal_E;
void main() {
  vec4 p_E = X_EB * vec4(position_B, 1.0);
  position_E = p_E.xyz;
  normal_E = R_EB * normal_B;
  gl_Position = projection * p_E;
}
)";

// The fragment shaders: what they share (the inputs and the two-sided head-light shading of a
// fragment's albedo), then each one's own way of choosing the albedo.
constexpr const char* kFragmentCommon = R"(#version 330 core
in vec3 position_E;
in vec3 normal_E;
uniform vec4 base_rgba;
uniform int lighting;
uniform int orthographic;
out vec4 colour;
void Shade(vec3 albedo) {
  if (lighting == 0) {
    colour = vec4(albedo, base_rgba.a);
    return;
  }
  vec3 n = normalize(normal_E);
  if (!gl_FrontFacing) n = -n;                       // two-sided: inside faces lit too
  vec3 v = orthographic != 0 ? vec3(0.0, 0.0, 1.0) : normalize(-position_E);
  vec3 l = normalize(vec3(-0.35, 0.45, 1.0));        // head light, a little up and left
  float diffuse = max(dot(n, l), 0.0);
  float specular = pow(max(dot(n, normalize(l + v)), 0.0), 32.0);
  vec3 rgb = albedo * (0.28 + 0.72 * diffuse) + vec3(0.12 * specular);
  colour = vec4(min(rgb, vec3(1.0)), base_rgba.a);
}
)";

// The highlight flags: one R8 texel per triangle.
constexpr const char* kFragmentMain = R"(
uniform samplerBuffer highlight_flags;
uniform int has_highlight;
uniform vec3 highlight_rgb;
void main() {
  bool lit = has_highlight != 0 && texelFetch(highlight_flags, gl_PrimitiveID).r > 0.5;
  Shade(lit ? highlight_rgb : base_rgba.rgb);
}
)";

// A body with per-triangle colours (the heat): four R8 texels per triangle, R, G, B, A; A > 0.5
// replaces the body's colour.
constexpr const char* kColourFragmentMain = R"(
uniform samplerBuffer triangle_rgba;
uniform int has_triangle_rgba;
void main() {
  vec3 albedo = base_rgba.rgb;
  if (has_triangle_rgba != 0) {
    int t = 4 * gl_PrimitiveID;
    if (texelFetch(triangle_rgba, t + 3).r > 0.5)
      albedo = vec3(texelFetch(triangle_rgba, t).r, texelFetch(triangle_rgba, t + 1).r, texelFetch(triangle_rgba, t + 2).r);
  }
  Shade(albedo);
}
)";

struct Basis {
  Eigen::Vector3d superior, anterior, medial;  // orthonormal
};

Expected<Basis> Orthonormalise(const AnatomicalFrame& frame) {
  const auto fail = [](const std::string& what) {
    return Error{"", 0, "anatomy", what + " (superior, anterior and medial must be non-zero and not parallel)"};
  };
  const Eigen::Vector3d s_in = frame.superior_W, a_in = frame.anterior_W, m_in = frame.medial_W;
  if (!s_in.allFinite() || !a_in.allFinite() || !m_in.allFinite()) return fail("a direction is not finite");
  if (s_in.norm() < 1e-12 || a_in.norm() < 1e-12 || m_in.norm() < 1e-12) return fail("a direction is zero");
  Basis b;
  b.superior = s_in.normalized();
  Eigen::Vector3d a = a_in.normalized();
  a -= a.dot(b.superior) * b.superior;
  if (a.norm() < 1e-6) return fail("anterior is parallel to superior");
  b.anterior = a.normalized();
  Eigen::Vector3d m = m_in.normalized();
  m -= m.dot(b.superior) * b.superior + m.dot(b.anterior) * b.anterior;
  if (m.norm() < 1e-6) return fail("medial lies in the superior–anterior plane");
  b.medial = m.normalized();
  return b;
}

Eigen::Matrix4f ToFloat(const Eigen::Matrix4d& m) { return m.cast<float>(); }

// A filled disc of radius r (pixels) at (x, y), clipped at the border.
void FillDisc(RgbaImage& image, double x, double y, double r, const std::array<uint8_t, 3>& rgb) {
  for (int py = static_cast<int>(std::floor(y - r)); py <= static_cast<int>(std::ceil(y + r)); ++py)
    for (int px = static_cast<int>(std::floor(x - r)); px <= static_cast<int>(std::ceil(x + r)); ++px) {
      if (px < 0 || py < 0 || px >= image.width || py >= image.height) continue;
      const double dx = px + 0.5 - x, dy = py + 0.5 - y;
      if (dx * dx + dy * dy > r * r) continue;
      uint8_t* p = &image.rgba[4 * (static_cast<size_t>(py) * image.width + px)];
      p[0] = rgb[0], p[1] = rgb[1], p[2] = rgb[2], p[3] = 255;
    }
}

// The triad: each anatomical direction's eye-space projection (x right, y up) as an arrow from the
// corner's centre, the ones pointing away from the viewer first so that the nearer ones stay on top;
// labels S, A, M just past each tip.
Expected<bool> DrawTriad(RgbaImage& image, const Camera& camera, const Basis& basis) {
  const TriadPlacement at = TriadPlacementFor(image.width, image.height);
  const Eigen::Vector3d dirs[3] = {basis.superior, basis.anterior, basis.medial};
  const char* labels[3] = {"S", "A", "M"};
  int order[3] = {0, 1, 2};
  Eigen::Vector3d eye[3];
  for (int k = 0; k < 3; ++k) eye[k] = camera.X_EW.linear() * dirs[k];
  std::sort(order, order + 3, [&](int a, int b) { return eye[a].z() < eye[b].z(); });  // away (−z) first
  const double thick = std::max(1.5, at.length_px / 14.0);
  const int label_px = std::max(10, at.length_px / 3);
  for (int k : order) {
    const double dx = eye[k].x() * at.length_px, dy = -eye[k].y() * at.length_px;  // image y is down
    const double len = std::hypot(dx, dy);
    if (len < thick) {
      FillDisc(image, at.centre_x, at.centre_y, 2 * thick, kTriadRgb[k]);  // along the line of sight
    } else {
      for (int s = 0, n = static_cast<int>(std::ceil(len)); s <= n; ++s)
        FillDisc(image, at.centre_x + dx * s / n, at.centre_y + dy * s / n, thick, kTriadRgb[k]);
      FillDisc(image, at.centre_x + dx, at.centre_y + dy, 2 * thick, kTriadRgb[k]);  // the arrow's head
    }
    Expected<std::pair<int, int>> box = CaptionBoxSize(labels[k], label_px);
    if (!box) return box.error();
    // The label's box centred past the tip (or beside the dot).
    const double ux = len < thick ? 0.7 : dx / len, uy = len < thick ? -0.7 : dy / len;
    const double reach = std::max(len, 2 * thick) + 0.6 * std::max(box->first, box->second);
    Expected<bool> drawn = DrawCaption(image, labels[k], static_cast<int>(std::lround(at.centre_x + ux * reach - box->first / 2.0)),
                                       static_cast<int>(std::lround(at.centre_y + uy * reach - box->second / 2.0)), label_px);
    if (!drawn) return drawn.error();
  }
  return true;
}

// The colour bar: the ramp (t = 1 at the top), a one-pixel dark frame, the high and low labels to its
// left, level with its ends, and the title above it, right-aligned with the bar.
Expected<bool> DrawColourBar(RgbaImage& image, const ColourBar& bar) {
  const ColourBarPlacement at = ColourBarPlacementFor(image.width, image.height);
  for (int y = at.y0; y < at.y1; ++y) {
    const double t = at.y1 - 1 == at.y0 ? 1.0 : static_cast<double>(at.y1 - 1 - y) / (at.y1 - 1 - at.y0);
    const std::array<uint8_t, 3> rgb = HeatRgb(t);
    for (int x = at.x0; x < at.x1; ++x) {
      uint8_t* p = &image.rgba[4 * (static_cast<size_t>(y) * image.width + x)];
      const bool edge = x == at.x0 || x == at.x1 - 1 || y == at.y0 || y == at.y1 - 1;
      for (int k = 0; k < 3; ++k) p[k] = edge ? 60 : rgb[k];
      p[3] = 255;
    }
  }
  const int px = std::max(10, DefaultCaptionPixels(image.height) * 4 / 5);
  const auto label = [&](const std::string& text, int right_x, int centre_y) -> Expected<bool> {
    if (text.empty()) return true;
    Expected<std::pair<int, int>> box = CaptionBoxSize(text, px);
    if (!box) return box.error();
    return DrawCaption(image, text, std::max(0, right_x - box->first), std::max(0, centre_y - box->second / 2), px);
  };
  for (const auto& [text, y] : {std::pair{bar.high, at.y0}, std::pair{bar.low, at.y1 - 1}})
    if (Expected<bool> drawn = label(text, at.x0 - 3, y); !drawn) return drawn.error();
  if (!bar.title.empty()) {
    Expected<std::pair<int, int>> box = CaptionBoxSize(bar.title, px);
    if (!box) return box.error();
    Expected<bool> drawn = DrawCaption(image, bar.title, std::max(0, at.x1 - box->first), std::max(0, at.y0 - box->second - 12 - px / 2), px);
    if (!drawn) return drawn.error();
  }
  return true;
}

GLuint CompileShader(GLenum type, const char* source, std::string& log) {
  const GLuint shader = osmesa->glCreateShader(type);
  osmesa->glShaderSource(shader, 1, &source, nullptr);
  osmesa->glCompileShader(shader);
  GLint ok = 0;
  osmesa->glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char buffer[2048] = {};
    osmesa->glGetShaderInfoLog(shader, sizeof buffer, nullptr, buffer);
    log = buffer;
  }
  return ok ? shader : 0;
}

bool ColourInRange(const Eigen::Vector4f& c) {
  return c.allFinite() && (c.array() >= 0.0f).all() && (c.array() <= 1.0f).all();
}

// GPU arrays of one body: positions and normals per vertex, indices, and one flag per triangle.
struct MeshArrays {
  std::vector<float> positions;   // 3 per vertex
  std::vector<float> normals;     // 3 per vertex
  std::vector<uint32_t> indices;  // 3 per triangle
  // kFragmentMain: 1 per triangle, 255 when all three vertices have highlight ≥ 0.5. With heat
  // (kColourFragmentMain): 4 per triangle, its own colour R, G, B and 255 (0: the body's colour).
  std::vector<uint8_t> texels;
  bool own_colours = false;       // some triangle has its own colour (the highlight's or the heat's)
  bool colour_program = false;    // drawn with kColourFragmentMain (the body has heat)
};

uint8_t ToByte(float c) { return static_cast<uint8_t>(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f)); }

void Prepare(const RenderBody& body, MeshArrays& out) {
  const TriangleMesh& mesh = *body.mesh_B;
  const std::span<const float> highlight = body.highlight, heat = body.heat;
  const ShadingMesh shading = ShadingNormals(mesh);
  const size_t v = shading.positions.size(), f = mesh.triangles.size();
  out.positions.resize(3 * v);
  out.normals.resize(3 * v);
  for (size_t i = 0; i < v; ++i)
    for (int k = 0; k < 3; ++k) {
      out.positions[3 * i + k] = shading.positions[i][k];
      out.normals[3 * i + k] = shading.normals[i][k];
    }
  out.indices = shading.indices;
  out.own_colours = !highlight.empty() || !heat.empty();
  out.colour_program = !heat.empty();
  if (!out.colour_program) {  // the highlight flags alone
    out.texels.assign(f, 0);
    for (size_t t = 0; t < f && !highlight.empty(); ++t) {
      bool lit = true;
      for (int c = 0; c < 3; ++c)
        if (!(highlight[mesh.triangles[t][c]] >= 0.5f)) lit = false;
      out.texels[t] = lit ? 255 : 0;
    }
    return;
  }
  out.texels.assign(4 * f, 0);
  const std::array<uint8_t, 3> patch = {ToByte(body.highlight_rgba[0]), ToByte(body.highlight_rgba[1]),
                                        ToByte(body.highlight_rgba[2])};
  for (size_t t = 0; t < f; ++t) {
    std::optional<std::array<uint8_t, 3>> rgb;
    if (!heat.empty()) {
      double sum = 0;
      bool hot = true;
      for (int c = 0; c < 3; ++c) {
        const float h = heat[mesh.triangles[t][c]];
        if (!(h > 0.0f)) hot = false;
        sum += h;
      }
      if (hot) rgb = HeatRgb(sum / 3);
    }
    if (!rgb && !highlight.empty()) {
      bool lit = true;
      for (int c = 0; c < 3; ++c)
        if (!(highlight[mesh.triangles[t][c]] >= 0.5f)) lit = false;
      if (lit) rgb = patch;
    }
    if (!rgb) continue;
    for (int k = 0; k < 3; ++k) out.texels[4 * t + k] = (*rgb)[k];
    out.texels[4 * t + 3] = 255;
  }
}

}  // namespace

Expected<CameraView> ParseCameraView(std::string_view name) {
  for (CameraView v : {CameraView::kLateral, CameraView::kMedial, CameraView::kAnterior, CameraView::kPosterior,
                       CameraView::kSuperior, CameraView::kOblique})
    if (CameraViewName(v) == name) return v;
  return Error{"", 0, "view",
               "unknown view '" + std::string(name) +
                   "'; expected lateral, medial, anterior, posterior, superior or oblique"};
}

std::string_view CameraViewName(CameraView view) {
  switch (view) {
    case CameraView::kLateral: return "lateral";
    case CameraView::kMedial: return "medial";
    case CameraView::kAnterior: return "anterior";
    case CameraView::kPosterior: return "posterior";
    case CameraView::kSuperior: return "superior";
    case CameraView::kOblique: return "oblique";
  }
  JOINTSYNTH_DEMAND(false);
  return {};
}

Eigen::Vector3d Camera::Project(const Eigen::Vector3d& p_W, int width, int height) const {
  const Eigen::Vector3d p_E = X_EW * p_W;
  const double depth = -p_E.z();
  double ndc_x, ndc_y;
  if (projection == Projection::kPerspective) {
    ndc_x = p_E.x() / (depth * half_height * aspect);
    ndc_y = p_E.y() / (depth * half_height);
  } else {
    ndc_x = p_E.x() / (half_height * aspect);
    ndc_y = p_E.y() / half_height;
  }
  return {(ndc_x + 1) / 2 * width, (1 - ndc_y) / 2 * height, depth};
}

Expected<Camera> FrameCamera(const Eigen::AlignedBox3d& focus_W, double aspect, const CameraOptions& options) {
  JOINTSYNTH_DEMAND(!focus_W.isEmpty() && aspect > 0 && options.margin >= 1);
  if (!(options.fov_y_deg > 0 && options.fov_y_deg < 120))
    return Error{"", 0, "fov_y_deg", "expected a field of view in (0, 120) degrees, got " +
                                         FormatDouble(options.fov_y_deg)};
  Expected<Basis> basis = Orthonormalise(options.anatomy);
  if (!basis) return basis.error();
  const Basis& b = *basis;
  Eigen::Vector3d dir = b.anterior, up = b.superior;  // dir: from the target towards the eye
  switch (options.view) {
    case CameraView::kLateral: dir = -b.medial; break;
    case CameraView::kMedial: dir = b.medial; break;
    case CameraView::kAnterior: dir = b.anterior; break;
    case CameraView::kPosterior: dir = -b.anterior; break;
    case CameraView::kSuperior: dir = b.superior; up = b.anterior; break;
    case CameraView::kOblique: dir = (b.anterior - b.medial + b.superior).normalized(); break;
  }
  const Eigen::Vector3d forward = -dir;
  const Eigen::Vector3d right = forward.cross(up).normalized();
  const Eigen::Vector3d up_e = right.cross(forward);
  const Eigen::Vector3d centre = focus_W.center();

  Camera cam;
  cam.projection = options.projection;
  cam.aspect = aspect;
  const double radius = std::max(0.5 * focus_W.diagonal().norm(), 1e-6);
  double distance = 0;
  if (options.projection == Projection::kPerspective) {
    const double tan_y = std::tan(options.fov_y_deg * std::numbers::pi / 360.0);
    const double tan_x = tan_y * aspect;
    cam.half_height = tan_y;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d q =
          focus_W.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner)) - centre;
      const double x = q.dot(right), y = q.dot(up_e), z = q.dot(dir);
      distance = std::max({distance, z + options.margin * std::abs(x) / tan_x,
                           z + options.margin * std::abs(y) / tan_y, z + 1e-3 * radius});
    }
  } else {
    double half = 0;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d q =
          focus_W.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner)) - centre;
      half = std::max({half, std::abs(q.dot(up_e)), std::abs(q.dot(right)) / aspect});
    }
    cam.half_height = std::max(options.margin * half, 1e-6);
    distance = 2 * radius + 1;
  }
  const Eigen::Vector3d eye = centre + distance * dir;
  Eigen::Matrix3d R_EW;
  R_EW.row(0) = right.transpose();
  R_EW.row(1) = up_e.transpose();
  R_EW.row(2) = -forward.transpose();
  cam.X_EW.linear() = R_EW;
  cam.X_EW.translation() = -R_EW * eye;
  cam.near_mm = std::max(distance - radius, 1e-3 * distance);
  cam.far_mm = distance + radius;
  return cam;
}

ShadingMesh ShadingNormals(const TriangleMesh& mesh, double crease_deg) {
  const size_t nv = mesh.vertices.size(), nf = mesh.triangles.size();
  // Face normals; the cross product's length is twice the area (area weighting for free).
  std::vector<Eigen::Vector3d> area_normal(nf);
  std::vector<Eigen::Vector3d> unit(nf, Eigen::Vector3d::Zero());
  for (size_t t = 0; t < nf; ++t) {
    const auto& tri = mesh.triangles[t];
    for (int c = 0; c < 3; ++c) JOINTSYNTH_DEMAND(tri[c] >= 0 && static_cast<size_t>(tri[c]) < nv);
    area_normal[t] = (mesh.vertices[tri[1]] - mesh.vertices[tri[0]]).cross(mesh.vertices[tri[2]] - mesh.vertices[tri[0]]);
    const double len = area_normal[t].norm();
    if (len > 0 && std::isfinite(len)) unit[t] = area_normal[t] / len;
    else area_normal[t].setZero();
  }
  // Positions: vertices at the same position form one group (sorted by position, so deterministic).
  std::vector<int32_t> order(nv);
  for (size_t i = 0; i < nv; ++i) order[i] = static_cast<int32_t>(i);
  const auto less = [&](int32_t a, int32_t b) {
    const Eigen::Vector3d &p = mesh.vertices[a], &q = mesh.vertices[b];
    if (p.x() != q.x()) return p.x() < q.x();
    if (p.y() != q.y()) return p.y() < q.y();
    if (p.z() != q.z()) return p.z() < q.z();
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<int32_t> group(nv);
  int32_t groups = 0;
  for (size_t k = 0; k < nv; ++k) {
    if (k > 0 && mesh.vertices[order[k]] != mesh.vertices[order[k - 1]]) ++groups;
    group[order[k]] = groups;
  }
  if (nv > 0) ++groups;
  // The corners around each position (compressed rows: corner = 3·t + c).
  std::vector<int32_t> first(static_cast<size_t>(groups) + 1, 0);
  for (const auto& tri : mesh.triangles)
    for (int c = 0; c < 3; ++c) ++first[group[tri[c]] + 1];
  for (int32_t g = 0; g < groups; ++g) first[g + 1] += first[g];
  std::vector<int32_t> corners(3 * nf), fill(first.begin(), first.end() - 1);
  for (size_t t = 0; t < nf; ++t)
    for (int c = 0; c < 3; ++c) corners[fill[group[mesh.triangles[t][c]]]++] = static_cast<int32_t>(3 * t + c);
  const double cos_crease = std::cos(crease_deg * std::numbers::pi / 180.0);
  ShadingMesh out;
  out.indices.assign(3 * nf, 0);
  out.positions.reserve(nv);
  out.normals.reserve(nv);
  out.source_vertex.reserve(nv);
  std::vector<std::pair<int32_t, Eigen::Vector3f>> made;  // (source vertex, normal) → shading vertex, per group
  std::vector<uint32_t> made_index;
  for (int32_t g = 0; g < groups; ++g) {
    made.clear();
    made_index.clear();
    for (int32_t k = first[g]; k < first[g + 1]; ++k) {
      const int32_t corner = corners[k], t = corner / 3;
      const int32_t v = mesh.triangles[t][corner % 3];
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      const bool flat = unit[t].squaredNorm() == 0;
      for (int32_t q = first[g]; q < first[g + 1]; ++q) {
        const int32_t f = corners[q] / 3;
        // A face with two corners here (possible only at zero area) contributes nothing anyway.
        if (flat || unit[f].dot(unit[t]) >= cos_crease) sum += area_normal[f];
      }
      // Each face at most once: a face of non-zero area has one corner per position.
      const double len = sum.norm();
      const Eigen::Vector3f n = len > 0 ? Eigen::Vector3f((sum / len).cast<float>()) : Eigen::Vector3f::Zero();
      uint32_t index = 0;
      bool found = false;
      for (size_t m = 0; m < made.size() && !found; ++m)
        if (made[m].first == v && made[m].second == n) {
          index = made_index[m];
          found = true;
        }
      if (!found) {
        index = static_cast<uint32_t>(out.positions.size());
        out.positions.push_back(mesh.vertices[v].cast<float>());
        out.normals.push_back(n);
        out.source_vertex.push_back(v);
        made.emplace_back(v, n);
        made_index.push_back(index);
      }
      out.indices[corner] = index;
    }
  }
  return out;
}

struct Renderer::Impl {
  int width = 0, height = 0, samples = 0;
  OSMesaContext context = nullptr;
  std::vector<uint8_t> osmesa_buffer;  // OSMesa's own colour buffer (unused for drawing)
  // [0] kFragmentMain (the highlight flags), [1] kColourFragmentMain (per-triangle colours).
  struct Program {
    GLuint id = 0;
    GLint u_X_EB = -1, u_R_EB = -1, u_projection = -1, u_base = -1, u_lighting = -1, u_ortho = -1,
          u_texels = -1, u_has_texels = -1, u_highlight = -1;
  };
  Program programs[2];
  GLuint vao = 0;
  GLuint ms_fbo = 0, ms_colour = 0, ms_depth = 0;   // multisampled target (samples > 0)
  GLuint fbo = 0, colour = 0, depth = 0;            // single-sample target / resolve
  std::vector<GLuint> buffers;                      // 4 per body slot: position, normal, index, flags
  std::vector<GLuint> textures;                     // 1 per body slot: the flags' buffer texture
  MeshArrays scratch;
  std::vector<GLsizei> index_counts;                // per body slot, of the current frame
  std::vector<bool> has_colours;                    // per body slot: some triangle has its own colour
  std::vector<int> program_of;                      // per body slot: 0 or 1 (programs)
  std::vector<uint8_t> readback;

  void BeginFrame(const RenderOptions& options, const Camera& cam);  // clear, program, projection
  int64_t Upload(std::span<const RenderBody> bodies);                 // returns the triangle count
  void Draw(const RenderBody& body, size_t slot, const Camera& cam);
  void DrawAll(std::span<const RenderBody> bodies, const Camera& cam);  // opaque, then transparent
  Expected<RgbaImage> ReadBack();

  bool MakeCurrent() {
    return osmesa->OSMesaMakeCurrent(context, osmesa_buffer.data(), GL_UNSIGNED_BYTE, width, height);
  }
  ~Impl() {
    if (!context) return;
    if (MakeCurrent()) {
      if (!buffers.empty()) osmesa->glDeleteBuffers(static_cast<GLsizei>(buffers.size()), buffers.data());
      if (!textures.empty()) osmesa->glDeleteTextures(static_cast<GLsizei>(textures.size()), textures.data());
      osmesa->glDeleteVertexArrays(1, &vao);
      for (const Program& p : programs) osmesa->glDeleteProgram(p.id);
      osmesa->glDeleteFramebuffers(1, &fbo);
      osmesa->glDeleteRenderbuffers(1, &colour);
      osmesa->glDeleteRenderbuffers(1, &depth);
      if (ms_fbo) {
        osmesa->glDeleteFramebuffers(1, &ms_fbo);
        osmesa->glDeleteRenderbuffers(1, &ms_colour);
        osmesa->glDeleteRenderbuffers(1, &ms_depth);
      }
    }
    osmesa->OSMesaDestroyContext(context);
  }
};

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Renderer::~Renderer() = default;
int Renderer::width() const { return impl_->width; }
int Renderer::height() const { return impl_->height; }

Expected<std::unique_ptr<Renderer>> Renderer::Create(int width, int height, int msaa_samples) {
  if (width < 1 || height < 1 || width > 8192 || height > 8192)
    return Error{"", 0, "size", "expected an image size within 1..8192 × 1..8192, got " + std::to_string(width) +
                                    "x" + std::to_string(height)};
  JOINTSYNTH_DEMAND(msaa_samples >= 0);
  if (Expected<const OsmesaApi*> api = LoadOsmesa(); !api.ok()) return api.error();
  auto impl = std::make_unique<Impl>();
  impl->width = width;
  impl->height = height;
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                         OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                         OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  impl->context = osmesa->OSMesaCreateContextAttribs(attribs, nullptr);
  if (!impl->context)
    return Error{"", 0, "renderer", "OSMesa could not create an OpenGL 3.3 core context"};
  impl->osmesa_buffer.assign(static_cast<size_t>(width) * height * 4, 0);
  if (!impl->MakeCurrent()) return Error{"", 0, "renderer", "OSMesaMakeCurrent failed"};

  for (int k = 0; k < 2; ++k) {
    std::string log;
    const GLuint vs = CompileShader(GL_VERTEX_SHADER, kVertexShader, log);
    const std::string fragment = std::string(kFragmentCommon) + (k == 0 ? kFragmentMain : kColourFragmentMain);
    const GLuint fs = vs ? CompileShader(GL_FRAGMENT_SHADER, fragment.c_str(), log) : 0;
    if (!vs || !fs) return Error{"", 0, "renderer", "shader compilation failed: " + log};
    Impl::Program& p = impl->programs[k];
    p.id = osmesa->glCreateProgram();
    osmesa->glAttachShader(p.id, vs);
    osmesa->glAttachShader(p.id, fs);
    osmesa->glLinkProgram(p.id);
    osmesa->glDeleteShader(vs);
    osmesa->glDeleteShader(fs);
    GLint linked = 0;
    osmesa->glGetProgramiv(p.id, GL_LINK_STATUS, &linked);
    if (!linked) return Error{"", 0, "renderer", "shader link failed"};
    p.u_X_EB = osmesa->glGetUniformLocation(p.id, "X_EB");
    p.u_R_EB = osmesa->glGetUniformLocation(p.id, "R_EB");
    p.u_projection = osmesa->glGetUniformLocation(p.id, "projection");
    p.u_base = osmesa->glGetUniformLocation(p.id, "base_rgba");
    p.u_lighting = osmesa->glGetUniformLocation(p.id, "lighting");
    p.u_ortho = osmesa->glGetUniformLocation(p.id, "orthographic");
    p.u_texels = osmesa->glGetUniformLocation(p.id, k == 0 ? "highlight_flags" : "triangle_rgba");
    p.u_has_texels = osmesa->glGetUniformLocation(p.id, k == 0 ? "has_highlight" : "has_triangle_rgba");
    p.u_highlight = k == 0 ? osmesa->glGetUniformLocation(p.id, "highlight_rgb") : -1;
  }
  osmesa->glGenVertexArrays(1, &impl->vao);

  GLint max_samples = 0;
  osmesa->glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  impl->samples = std::min(msaa_samples, static_cast<int>(max_samples));
  const auto make_target = [&](GLuint& fbo, GLuint& colour, GLuint& depth, int samples) {
    osmesa->glGenFramebuffers(1, &fbo);
    osmesa->glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    osmesa->glGenRenderbuffers(1, &colour);
    osmesa->glBindRenderbuffer(GL_RENDERBUFFER, colour);
    osmesa->glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, width, height);
    osmesa->glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
    osmesa->glGenRenderbuffers(1, &depth);
    osmesa->glBindRenderbuffer(GL_RENDERBUFFER, depth);
    osmesa->glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, width, height);
    osmesa->glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    return osmesa->glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
  };
  if (!make_target(impl->fbo, impl->colour, impl->depth, 0))
    return Error{"", 0, "renderer", "could not create a framebuffer of that size"};
  if (impl->samples > 0 && !make_target(impl->ms_fbo, impl->ms_colour, impl->ms_depth, impl->samples))
    return Error{"", 0, "renderer", "could not create a multisampled framebuffer"};
  if (osmesa->glGetError() != GL_NO_ERROR) return Error{"", 0, "renderer", "OpenGL error while setting up"};
  return std::unique_ptr<Renderer>(new Renderer(std::move(impl)));
}

namespace {

// Checks every body and returns the world bounds of all their vertices.
Expected<Eigen::AlignedBox3d> CheckBodies(std::span<const RenderBody> bodies) {
  Eigen::AlignedBox3d bounds_W;
  for (size_t i = 0; i < bodies.size(); ++i) {
    const RenderBody& b = bodies[i];
    JOINTSYNTH_DEMAND(b.mesh_B != nullptr);
    if (!b.highlight.empty() && b.highlight.size() != b.mesh_B->vertices.size())
      return Error{"", 0, "highlight", "body " + std::to_string(i) + ": expected " +
                                           std::to_string(b.mesh_B->vertices.size()) + " values, got " +
                                           std::to_string(b.highlight.size())};
    if (!b.heat.empty() && b.heat.size() != b.mesh_B->vertices.size())
      return Error{"", 0, "heat", "body " + std::to_string(i) + ": expected " +
                                      std::to_string(b.mesh_B->vertices.size()) + " values, got " +
                                      std::to_string(b.heat.size())};
    if (!ColourInRange(b.rgba) || !ColourInRange(b.highlight_rgba))
      return Error{"", 0, "rgba", "body " + std::to_string(i) + ": colour components must lie in [0, 1]"};
    for (const Eigen::Vector3d& p : b.mesh_B->vertices) bounds_W.extend(b.X_WB * p);
  }
  return bounds_W;
}

// Near and far planes: cover every vertex in front of the camera, not just the focus box.
void CoverBounds(const Eigen::AlignedBox3d& bounds_W, Camera& cam) {
  if (bounds_W.isEmpty()) return;
  double zmin = std::numeric_limits<double>::infinity(), zmax = 0;
  for (int corner = 0; corner < 8; ++corner) {
    const double z = -(cam.X_EW * bounds_W.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner))).z();
    zmin = std::min(zmin, z);
    zmax = std::max(zmax, z);
  }
  cam.far_mm = std::max(cam.far_mm, zmax * 1.01 + 1e-6);
  cam.near_mm = std::max(std::min(cam.near_mm, zmin * 0.99), cam.far_mm * 1e-5);
  if (cam.projection == Projection::kOrthographic && zmin < cam.near_mm) cam.near_mm = zmin - 1;
}

// OpenGL's projection matrix of the camera (eye → clip).
Eigen::Matrix4d ProjectionMatrix(const Camera& cam) {
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  const double n = cam.near_mm, f = cam.far_mm;
  const double t = cam.half_height, r = t * cam.aspect;  // perspective: at unit depth
  P(0, 0) = 1 / r;
  P(1, 1) = 1 / t;
  if (cam.projection == Projection::kPerspective) {
    P(2, 2) = -(f + n) / (f - n);
    P(2, 3) = -2 * f * n / (f - n);
    P(3, 2) = -1;
  } else {
    P(2, 2) = -2 / (f - n);
    P(2, 3) = -(f + n) / (f - n);
    P(3, 3) = 1;
  }
  return P;
}

// The order in which to draw: opaque bodies first (in the given order; the depth test makes it
// irrelevant), then transparent ones back to front (by the eye depth of their bounds' centre; ties by
// index). `transparent_from` is the index in the result where the transparent ones start.
std::vector<size_t> DrawOrder(std::span<const RenderBody> bodies, const Camera& cam, size_t& transparent_from) {
  std::vector<size_t> order, transparent;
  std::vector<double> depth_of(bodies.size(), 0.0);
  for (size_t i = 0; i < bodies.size(); ++i) {
    if (bodies[i].rgba[3] >= 1.0f) {
      order.push_back(i);
      continue;
    }
    transparent.push_back(i);
    Eigen::AlignedBox3d box;
    for (const Eigen::Vector3d& p : bodies[i].mesh_B->vertices) box.extend(bodies[i].X_WB * p);
    depth_of[i] = box.isEmpty() ? 0.0 : -(cam.X_EW * box.center()).z();
  }
  std::stable_sort(transparent.begin(), transparent.end(),
                   [&](size_t a, size_t b) { return depth_of[a] > depth_of[b]; });
  transparent_from = order.size();
  order.insert(order.end(), transparent.begin(), transparent.end());
  return order;
}

}  // namespace

void Renderer::Impl::BeginFrame(const RenderOptions& options, const Camera& cam) {
  osmesa->glBindFramebuffer(GL_FRAMEBUFFER, samples > 0 ? ms_fbo : fbo);
  osmesa->glViewport(0, 0, width, height);
  osmesa->glClearColor(options.background[0], options.background[1], options.background[2], 1.0f);
  osmesa->glClearDepth(1.0);
  osmesa->glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  osmesa->glDepthMask(GL_TRUE);
  osmesa->glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  osmesa->glEnable(GL_DEPTH_TEST);
  osmesa->glDisable(GL_CULL_FACE);
  osmesa->glBindVertexArray(vao);
  const Eigen::Matrix4f Pf = ToFloat(ProjectionMatrix(cam));
  for (const Program& p : programs) {
    osmesa->glUseProgram(p.id);
    osmesa->glUniformMatrix4fv(p.u_projection, 1, GL_FALSE, Pf.data());  // Eigen is column-major, as GL
    osmesa->glUniform1i(p.u_lighting, options.lighting ? 1 : 0);
    osmesa->glUniform1i(p.u_ortho, cam.projection == Projection::kOrthographic ? 1 : 0);
    osmesa->glUniform1i(p.u_texels, 0);  // texture unit 0
  }
}

int64_t Renderer::Impl::Upload(std::span<const RenderBody> bodies) {
  while (textures.size() < bodies.size()) {
    GLuint ids[4], tex = 0;
    osmesa->glGenBuffers(4, ids);
    buffers.insert(buffers.end(), ids, ids + 4);
    osmesa->glGenTextures(1, &tex);
    textures.push_back(tex);
  }
  index_counts.assign(bodies.size(), 0);
  has_colours.assign(bodies.size(), false);
  program_of.assign(bodies.size(), 0);
  int64_t triangles = 0;
  for (size_t i = 0; i < bodies.size(); ++i) {
    Prepare(bodies[i], scratch);
    has_colours[i] = scratch.own_colours;
    program_of[i] = scratch.colour_program ? 1 : 0;
    index_counts[i] = static_cast<GLsizei>(scratch.indices.size());
    triangles += static_cast<int64_t>(bodies[i].mesh_B->triangles.size());
    const auto upload = [&](GLenum target, GLuint id, const auto& v) {
      osmesa->glBindBuffer(target, id);
      osmesa->glBufferData(target, static_cast<GLsizeiptr>(v.size() * sizeof(v[0])), v.data(), GL_STREAM_DRAW);
    };
    upload(GL_ARRAY_BUFFER, buffers[4 * i + 0], scratch.positions);
    upload(GL_ARRAY_BUFFER, buffers[4 * i + 1], scratch.normals);
    // The element buffer binding is VAO state; it is re-bound before each draw.
    upload(GL_ARRAY_BUFFER, buffers[4 * i + 2], scratch.indices);
    if (scratch.texels.empty()) scratch.texels.assign(4, 0);  // a buffer texture needs ≥ 1 texel
    upload(GL_TEXTURE_BUFFER, buffers[4 * i + 3], scratch.texels);
    osmesa->glBindTexture(GL_TEXTURE_BUFFER, textures[i]);
    osmesa->glTexBuffer(GL_TEXTURE_BUFFER, GL_R8, buffers[4 * i + 3]);
  }
  return triangles;
}

void Renderer::Impl::Draw(const RenderBody& b, size_t slot, const Camera& cam) {
  const Eigen::Isometry3d X_EB = cam.X_EW * b.X_WB;
  const Eigen::Matrix4f M = ToFloat(X_EB.matrix());
  const Eigen::Matrix3f R = X_EB.linear().cast<float>();
  const Program& p = programs[program_of[slot]];
  osmesa->glUseProgram(p.id);
  osmesa->glUniformMatrix4fv(p.u_X_EB, 1, GL_FALSE, M.data());
  osmesa->glUniformMatrix3fv(p.u_R_EB, 1, GL_FALSE, R.data());
  osmesa->glUniform4f(p.u_base, b.rgba[0], b.rgba[1], b.rgba[2], b.rgba[3]);
  if (p.u_highlight >= 0) osmesa->glUniform3f(p.u_highlight, b.highlight_rgba[0], b.highlight_rgba[1], b.highlight_rgba[2]);
  osmesa->glUniform1i(p.u_has_texels, has_colours[slot] ? 1 : 0);
  for (GLuint a = 0; a < 2; ++a) {
    osmesa->glBindBuffer(GL_ARRAY_BUFFER, buffers[4 * slot + a]);
    osmesa->glEnableVertexAttribArray(a);
    osmesa->glVertexAttribPointer(a, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  }
  osmesa->glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffers[4 * slot + 2]);
  osmesa->glActiveTexture(GL_TEXTURE0);
  osmesa->glBindTexture(GL_TEXTURE_BUFFER, textures[slot]);
  osmesa->glDrawElements(GL_TRIANGLES, index_counts[slot], GL_UNSIGNED_INT, nullptr);
}

void Renderer::Impl::DrawAll(std::span<const RenderBody> bodies, const Camera& cam) {
  size_t transparent_from = 0;
  const std::vector<size_t> order = DrawOrder(bodies, cam, transparent_from);
  osmesa->glDisable(GL_BLEND);
  osmesa->glDepthFunc(GL_LESS);
  for (size_t k = 0; k < transparent_from; ++k) Draw(bodies[order[k]], order[k], cam);
  osmesa->glEnable(GL_BLEND);
  osmesa->glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);
  for (size_t k = transparent_from; k < order.size(); ++k) {
    // Pass 1: depth only, so pass 2 blends only the body's nearest layer, once per pixel.
    osmesa->glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    osmesa->glDepthFunc(GL_LESS);
    Draw(bodies[order[k]], order[k], cam);
    osmesa->glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    osmesa->glDepthFunc(GL_EQUAL);
    Draw(bodies[order[k]], order[k], cam);
  }
  osmesa->glDisable(GL_BLEND);
  osmesa->glDepthFunc(GL_LESS);
}

Expected<RgbaImage> Renderer::Impl::ReadBack() {
  if (samples > 0) {
    osmesa->glBindFramebuffer(GL_READ_FRAMEBUFFER, ms_fbo);
    osmesa->glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
    osmesa->glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  osmesa->glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
  osmesa->glPixelStorei(GL_PACK_ALIGNMENT, 1);
  readback.resize(static_cast<size_t>(width) * height * 4);
  osmesa->glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, readback.data());
  if (const GLenum err = osmesa->glGetError(); err != GL_NO_ERROR)
    return Error{"", 0, "renderer", "OpenGL error " + std::to_string(err) + " while drawing"};
  RgbaImage img;
  img.width = width;
  img.height = height;
  img.rgba.resize(readback.size());
  const size_t row = static_cast<size_t>(width) * 4;
  for (int y = 0; y < height; ++y)  // GL's row 0 is the bottom
    std::memcpy(&img.rgba[y * row], &readback[(height - 1 - y) * row], row);
  for (size_t p = 3; p < img.rgba.size(); p += 4) img.rgba[p] = 255;
  return img;
}

Expected<RenderResult> Renderer::Render(std::span<const RenderBody> bodies, const RenderOptions& options) {
  JOINTSYNTH_DEMAND(!bodies.empty() && options.caption_px >= 0);
  Impl& im = *impl_;
  Expected<Eigen::AlignedBox3d> bounds_W = CheckBodies(bodies);
  if (!bounds_W) return bounds_W.error();
  const Eigen::AlignedBox3d focus = options.focus_W ? *options.focus_W : *bounds_W;
  if (focus.isEmpty()) return Error{"", 0, "focus", "nothing to frame: no vertices and no focus box"};
  Expected<Camera> camera = FrameCamera(focus, static_cast<double>(im.width) / im.height, options.camera);
  if (!camera) return camera.error();
  RenderResult result;
  result.camera = *camera;
  CoverBounds(*bounds_W, result.camera);

  if (!im.MakeCurrent()) return Error{"", 0, "renderer", "OSMesaMakeCurrent failed"};
  im.BeginFrame(options, result.camera);
  result.triangles = im.Upload(bodies);
  im.DrawAll(bodies, result.camera);
  Expected<RgbaImage> image = im.ReadBack();
  if (!image) return image.error();
  result.image = std::move(image).value();
  if (!options.caption.empty()) {
    // One size for every frame (the caller's, or the image height's default): never shrunk per frame.
    const int px = options.caption_px > 0 ? options.caption_px : DefaultCaptionPixels(im.height);
    Expected<bool> drawn = DrawCaption(result.image, options.caption, 4, 4, px);
    if (!drawn) return drawn.error();
  }
  if (options.triad) {
    Expected<Basis> basis = Orthonormalise(options.camera.anatomy);  // FrameCamera accepted it
    if (!basis) return basis.error();
    Expected<bool> drawn = DrawTriad(result.image, result.camera, *basis);
    if (!drawn) return drawn.error();
  }
  if (options.colour_bar) {
    Expected<bool> drawn = DrawColourBar(result.image, *options.colour_bar);
    if (!drawn) return drawn.error();
  }
  return result;
}

std::array<uint8_t, 3> HeatRgb(double t) {
  const double u = std::isnan(t) ? 0.0 : 4 * std::clamp(t, 0.0, 1.0);
  const int k = std::min(3, static_cast<int>(u));
  const double w = u - k;
  std::array<uint8_t, 3> rgb;
  for (int c = 0; c < 3; ++c)
    rgb[c] = static_cast<uint8_t>(std::lround((1 - w) * kHeatStops[k][c] + w * kHeatStops[k + 1][c]));
  return rgb;
}

ColourBarPlacement ColourBarPlacementFor(int width, int height) {
  ColourBarPlacement at;
  const int bar_w = std::max(8, std::min(width, height) / 40);
  const int inset = std::max(6, std::min(width, height) / 30);
  at.x1 = std::max(1, width - inset);
  at.x0 = std::max(0, at.x1 - bar_w);
  at.y0 = std::min(height - 1, height / 4);
  at.y1 = std::max(at.y0 + 1, height - height / 4);
  return at;
}

TriadPlacement TriadPlacementFor(int width, int height) {
  TriadPlacement at;
  at.length_px = std::max(16, std::min(width, height) / 10);
  const int inset = static_cast<int>(std::lround(1.6 * at.length_px)) + 4;
  at.centre_x = inset;
  at.centre_y = height - 1 - inset;
  return at;
}

}  // namespace jointsynth
