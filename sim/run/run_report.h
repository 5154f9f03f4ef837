#pragma once
// The report of a run folder (the README's main job): what `jointsynth simulate` leaves next to
// path.csv / transforms.csv / run.json (sim/run/run_files.h) so that a researcher can open one page:
//   animation.gif   the path of motion (GIF: what every browser shows), and animation.mp4 (H.264);
//   poster.png      the middle feasible step, also the MP4's poster on the page;
//   plots/dofs.svg|png       every DOF against the stepped value;
//   plots/measures.svg|png   f, A (mm²) and D (mm) against the stepped value;
//   index.html      a self-contained page (inline CSS, relative links, no external resource) with the
//                   animation, the plots, the run summary from run.json (axis direction, inclination,
//                   deviation, dispersion; steps, evaluations, timings) and path.csv as a table.
// Also the building blocks that `jointsynth render` and `jointsynth plot` share with it: the step
// captions, the frames of a run folder, rendering frames in parallel (OSMesa, bridge/render/renderer.h) and
// the two path plots (PLplot, bridge/render/plot.h).
//
// Frames: the fixed body at its placement, the moving body at each step's world motion
// (transforms.csv); the measured body's contact patch in red, the moving body semi-transparent, the
// anatomical triad (S, A, M) in the bottom-left corner. One camera for every frame (framed on the
// union of all frames' bounds). A body read from a mesh file is drawn with the file's own triangles
// (Scene::fixed_surface_W / moving_surface_W, moved by the step's motion), its contact patch taken
// from the voxel display surface (sim/run/body_surfaces.h) at each mesh vertex's nearest display
// vertex; a shape or label-map body is drawn as its display surface (marching cubes at ½).
//
// Every file appears atomically (temp + rename); a failure leaves the files written before it and
// no temporary file. Frames and files do not depend on the thread count.
//
// This header does not include bridge/render/renderer.h (OSMesa stays behind sim/run); images are
// forward-declared.

#include <chrono>
#include <filesystem>
#include <optional>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "bridge/render/plot.h"
#include "sim/scene/scene.h"
#include "voxel/base/error.h"

namespace jointsynth {

struct RgbaImage;  // bridge/render/renderer.h

/// One frame of a path animation.
struct PathFrame {
  double step = 0;                                             // the stepped DOF, file units (mm, deg)
  Eigen::Isometry3d motion_W = Eigen::Isometry3d::Identity();  // the moving body's world motion
  std::string caption;                                         // drawn top-left; empty: none
};

/// "roll 2.5 deg  f 19.8 mm  A 45.6 mm2  D 0.12 mm" and, on a second line when path.csv has the joint
/// coordinates, "DF 0.3  INV 1.9  IR -0.4 deg  MED 0.12  ANT -0.30  SUP 0.05 mm", from the row of `path`
/// whose step equals `step` (file units; printed as path.csv prints it); just "roll 2.5 deg" without
/// a path or a matching row, "... infeasible" for an infeasible row.
std::string StepCaption(const Scene& scene, double step, const PathTable* path);

/// The stepped DOF as an axis label, e.g. "horizontal (mm)", with its anatomical name where its axis
/// is an anatomical one (SteppedDofLabel, sim/scene/joint_coordinates.h): "yaw = inversion (+) /
/// eversion (deg)".
std::string StepAxisLabel(const SceneSpec& spec);

/// The reported criterion's name with its unit: "f = A/D (mm)" (Hamilton), "f = A (mm²)" (contact
/// area) or "U (mm⁴)" (congruence); `plplot` spells the superscript for PLplot ("mm#u2#d"), else as
/// HTML ("mm&sup2;").
std::string CriterionLabel(const MotionSpec& motion, bool plplot);
/// The criterion's name for people: "Hamilton", "contact area" or "congruence".
std::string_view CriterionName(const MotionSpec& motion);

/// A duration for people: "3.1 ms", "52 ms", "1.25 s", "73.4 s", "412 s" (three significant digits,
/// in ms below one second).
std::string FormatDuration(double seconds);

/// The frames of a run folder: one per row of run_dir/transforms.csv (the feasible steps), captioned
/// with StepCaption(path). Errors: transforms.csv's (missing, malformed).
Expected<std::vector<PathFrame>> ReadRunFrames(const Scene& scene, const std::filesystem::path& run_dir,
                                               const PathTable* path);

struct FrameRenderOptions {
  int width = 640, height = 480;  // pixels
  std::string view = "oblique";   // bridge/render/renderer.h CameraView name
  int threads = 1;                // OSMesa contexts rendering in parallel (pixels do not depend on it)
  int msaa = 4;                   // anti-aliasing samples per pixel, 0: off
  /// The contact map: the moving body hidden, the fixed body alone with its contact patch coloured by
  /// how hard the bodies press there (sim/run/contact_depth.h: penetration, or the congruence layer's
  /// compression; pale yellow where the patch has none) and a colour bar from 0 to the largest over
  /// all the frames (one scale for an animation).
  bool contact_map = false;
  bool triad = true;              // the anatomical triad in the bottom-left corner
  bool source_meshes = true;      // mesh bodies drawn with their own triangles (false: display surfaces)
};

struct FrameRenderStats {
  int frames = 0;
  int threads = 0;       // contexts actually used (≤ frames)
  double seconds = 0;    // wall time including the surfaces and the sink
  int64_t triangles = 0; // triangles drawn in the first frame (every frame draws the same meshes)
  bool fixed_mesh = false, moving_mesh = false;  // which bodies were drawn from their mesh files
  /// contact_map: the largest depth (mm) on the fixed body over the frames (the colour bar's top), and
  /// its quantity's name.
  double max_depth_mm = 0;
  std::string depth_quantity;
  bool stopped = false;  // the sink returned false: the frames after that one were not rendered
};

/// Called with every image in frame order (index into `frames`). false stops the rendering after this
/// frame (FrameRenderStats::stopped); an error stops it and is returned.
using FrameSink = std::function<Expected<bool>(size_t index, const RgbaImage& image)>;

/// Builds the two bodies' surfaces once and renders `frames` (at least one) in order, in parallel
/// chunks, each image handed to `sink`. Errors: a bad view name (field "view"), the renderer's
/// (size, OSMesa context), the sink's.
Expected<FrameRenderStats> RenderPathFrames(const Scene& scene, std::span<const PathFrame> frames,
                                            const FrameRenderOptions& options, const FrameSink& sink);

/// The DOF plot's panels: the six joint coordinates (sim/scene/joint_coordinates.h) against the step
/// when every run's path.csv has them, else the motion-frame DOFs (PathDofPanels, an older path.csv).
std::vector<PlotPanel> JointCoordinatePanels(std::span<const PathTable> runs, const std::string& step_label);

/// Writes out_dir/dofs.<ext> (JointCoordinatePanels) and out_dir/measures.<ext> (ext "svg" or "png") of `runs` (at least
/// one; overlaid) and returns the two paths. `title` heads each page. out_dir is created if needed.
/// Errors: bridge/render/plot.h's, or an uncreatable folder (file = out_dir).
Expected<std::vector<std::filesystem::path>> WritePathPlots(std::span<const PathTable> runs,
                                                            const std::string& step_label,
                                                            const std::filesystem::path& out_dir,
                                                            PlotFormat format, int width_px, int height_px,
                                                            const std::string& title,
                                                            const std::string& f_label = "f");

struct RunReportOptions {
  bool render = true;                // false: no animation and no poster (plots and page only)
  bool mp4 = true, gif = true;       // which animations (with render)
  FrameRenderOptions frames;         // size, view, threads, msaa
  int fps = 8;                       // animation frames per second
  int plot_width = 1200, plot_height = 900;
  /// When the invocation that made the run started (simulate's own start): the page's wall time is
  /// measured from it to the moment index.html is written, so it includes making the report.
  /// nullopt: from the start of WriteRunReport, added to run.json's seconds_this_invocation.
  std::optional<std::chrono::steady_clock::time_point> invocation_start;
  /// Progress: called after each rendered frame (done, total). May be empty.
  std::function<void(size_t done, size_t total)> on_frame;
  /// Asked after each rendered frame: true stops the report there (RunReport::stopped), leaving no
  /// animation, poster, plot or page of this report (the files an earlier report wrote stay). May be empty.
  std::function<bool()> stop_requested;
};

struct RunReport {
  std::filesystem::path index_html;          // run_dir/index.html
  std::vector<std::filesystem::path> files;  // every file written, index.html last
  int frames = 0;                            // frames rendered (0 without render or feasible steps)
  double render_seconds = 0;                 // rendering + encoding
  double plot_seconds = 0;
  /// The still views of the middle feasible step (relative paths under views/, with captions in
  /// plain text): medial.png, superior.png and contact.png (the contact map: the fixed body from
  /// superior with the moving body hidden, coloured by the depth of the pressing).
  std::vector<std::pair<std::string, std::string>> views;
  bool stopped = false;  // stop_requested ended it: nothing of this report is written
};

/// Reads run_dir's path.csv, transforms.csv and run.json (written by WriteRunFolder for `scene`) and
/// writes the files listed at the top into run_dir. A run without a feasible step gets no
/// animation (the page says so). Errors: the run folder's files (missing, malformed), the renderer's,
/// the encoders', PLplot's, or an unwritable folder; each names the file.
Expected<RunReport> WriteRunReport(const Scene& scene, const std::filesystem::path& run_dir,
                                   const RunReportOptions& options = {});

}  // namespace jointsynth
