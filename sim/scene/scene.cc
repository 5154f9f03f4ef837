#include "sim/scene/scene.h"

#include <cmath>
#include <string>
#include <utility>

#include "sim/scene/congruence_bodies.h"
#include "voxel/support/parallel.h"
#include "voxel/contact/smooth_field.h"
#include "voxel/geometry/marching_cubes.h"
#include "voxel/geometry/mesh_clean.h"
#include "voxel/imaging/label_body.h"
#include "voxel/geometry/mesh_io.h"
#include "voxel/geometry/mesh_voxelize.h"
#include "voxel/geometry/shapes.h"
#include "voxel/imaging/volume_io.h"

namespace jointsynth {
namespace {

std::string BodyField(const SceneSpec& spec, const BodySpec& body, const char* key) {
  const int index = static_cast<int>(&body - spec.bodies.data());
  return "body[" + std::to_string(index) + "]." + key;
}

Error BodyError(const SceneSpec& spec, const BodySpec& body, const char* key, std::string message) {
  return Error{spec.file.string(), body.line, BodyField(spec, body, key), std::move(message)};
}

// A shape's or a label map's surface costs a marching-cubes pass and a weld: only the congruence
// criterion reads it (a mesh body's surface is its file, kept always).
bool NeedsSurface(const SceneSpec& spec) { return spec.motion.criterion == Criterion::kCongruence; }

// How much a voxel body's occupancy is blurred before its surface is taken (voxels): the robust
// method's smoothing (docs/method.md#anti-aliased-measures). Marching cubes of the 0/1 occupancy is a
// staircase of flat terraces half a voxel high, and the congruence criterion's layer, pressed in by
// about 0.1 mm at one body weight, would see the terraces: a voxelised ellipsoid on a plate tilts by
// 10–20° to lay a terrace flat. On the blurred occupancy the iso-0.5 surface is smooth and keeps a flat
// face where it was (the blur of a half-space is ½ on its boundary).
constexpr double kSurfaceSmoothingVox = 0.8;

// The voxels' boundary as a welded world-frame mesh (a shape's or a label map's surface): the iso-0.5
// surface of the occupancy blurred by kSurfaceSmoothingVox.
TriangleMesh OccupancySurface_W(const VoxelGrid& grid, int threads) {
  const SmoothField field(grid, kSurfaceSmoothingVox, threads);
  MarchingCubesOptions mc;
  mc.iso = 0.5;
  const double h = grid.voxel_mm();
  TriangleMesh mesh = CleanMesh(RunMarchingCubes(field.dims(), field.values(), h, mc).mesh).mesh;
  const Eigen::Vector3d shift_G = Eigen::Vector3d::Constant(-field.pad() * h);  // padded lattice → G
  for (Eigen::Vector3d& v : mesh.vertices) v = grid.X_WG() * (v + shift_G);
  return mesh;
}

// The body's grid, and its world surface in *surface_W (scene.h).
Expected<VoxelGrid> BuildGrid(const SceneSpec& spec, const BodySpec& body, TriangleMesh* surface_W) {
  if (const auto* shape = std::get_if<ShapeSource>(&body.source)) {
    Expected<VoxelGrid> grid = MakeShapeGrid(shape->shape, body.voxel_mm, shape->center_mm);
    if (grid.ok() && NeedsSurface(spec)) *surface_W = OccupancySurface_W(*grid, 1);
    return grid;
  }
  // A file-level error (the file's own name, line and field) keeps its text; the scene's field is
  // put in front so that the user sees both where in the scene and what in the file.
  const auto wrap = [&](const char* key, const Error& e) {
    return BodyError(spec, body, key, e.ToString());
  };
  if (const auto* labels = std::get_if<LabelsSource>(&body.source)) {
    Expected<LabelImage> image = ReadLabelImage(labels->file.string());
    if (!image.ok()) return wrap("labels.file", image.error());
    Expected<VoxelGrid> grid = GridFromLabels(*image, labels->labels, body.voxel_mm, labels->file.string());
    if (!grid.ok()) return wrap("labels.label", grid.error());
    if (NeedsSurface(spec)) *surface_W = OccupancySurface_W(*grid, 1);
    return grid;
  }
  const auto& mesh_source = std::get<MeshSource>(body.source);
  Expected<TriangleMesh> mesh = ReadMesh(mesh_source.file);
  if (!mesh.ok()) return wrap("mesh.file", mesh.error());
  VoxelizeOptions options;
  options.mesh_name = mesh_source.file.string();
  *surface_W = TransformMesh(*mesh, mesh_source.file_to_world);
  Expected<VoxelGrid> grid = VoxelizeMesh(*surface_W, body.voxel_mm, options);
  if (!grid.ok()) return wrap("mesh.file", grid.error());
  return grid;
}

}  // namespace

Expected<Scene> BuildSceneBodies(SceneSpec spec) {
  Scene scene;
  VoxelBody bodies[2];
  for (const BodySpec* body : {&spec.FixedBody(), &spec.MovingBody()}) {
    TriangleMesh& surface_W = body->fixed ? scene.fixed_surface_W : scene.moving_surface_W;
    Expected<VoxelGrid> grid = BuildGrid(spec, *body, &surface_W);
    if (!grid.ok()) return grid.error();
    if (grid->CountOccupied() == 0)
      return BodyError(spec, *body, "source",
                       "the body has no occupied voxel (no voxel centre lies inside it at this voxel_mm)");
    bodies[body->fixed ? 0 : 1] = VoxelBody(body->name, std::move(grid).value());
  }
  scene.fixed = std::move(bodies[0]);
  scene.moving = std::move(bodies[1]);
  const BodySpec& moving = spec.MovingBody();
  scene.origin_W_mm = moving.origin_mm ? *moving.origin_mm : scene.moving.grid().CentreOfMass_W_mm();
  scene.R_WN = spec.R_WN();
  scene.spec = std::move(spec);
  return scene;
}

Expected<Scene> BuildScene(SceneSpec spec, int threads) {
  Expected<Scene> built = BuildSceneBodies(std::move(spec));
  if (!built.ok()) return built.error();
  Scene& scene = *built;
  if (scene.spec.motion.criterion == Criterion::kCongruence) {
    Expected<CongruenceBodies> congruence = PrepareCongruenceBodies(scene, threads > 0 ? threads : DefaultThreadCount());
    if (!congruence.ok()) return congruence.error();
    scene.congruence = std::move(congruence).value();
  }
  return built;
}

Expected<Scene> LoadScene(const std::filesystem::path& file, const SceneLoadOptions& options, int threads) {
  Expected<SceneSpec> spec = LoadSceneFile(file, options);
  if (!spec.ok()) return spec.error();
  return BuildScene(std::move(spec).value(), threads);
}

}  // namespace jointsynth
