#include "sim/scene.h"

#include <cmath>
#include <string>
#include <utility>

#include "voxel/shapes.h"

namespace jointsynth {
namespace {

std::string BodyField(const SceneSpec& spec, const BodySpec& body, const char* key) {
  const int index = static_cast<int>(&body - spec.bodies.data());
  return "body[" + std::to_string(index) + "]." + key;
}

Error BodyError(const SceneSpec& spec, const BodySpec& body, const char* key, std::string message) {
  return Error{spec.file.string(), body.line, BodyField(spec, body, key), std::move(message)};
}

Expected<VoxelGrid> BuildGrid(const SceneSpec& spec, const BodySpec& body) {
  if (const auto* shape = std::get_if<ShapeSource>(&body.source)) {
    return MakeShapeGrid(shape->shape, body.voxel_mm, shape->center_mm);
  }
  return BodyError(spec, body, "source", "this body source is not supported by this build");
}

}  // namespace

Expected<Scene> BuildScene(SceneSpec spec) {
  Scene scene;
  VoxelBody bodies[2];
  for (const BodySpec* body : {&spec.FixedBody(), &spec.MovingBody()}) {
    Expected<VoxelGrid> grid = BuildGrid(spec, *body);
    if (!grid.ok()) return grid.error();
    if (grid->CountOccupied() == 0)
      return BodyError(spec, *body, "shape",
                       "the body has no occupied voxel (its lattice holds no voxel centre inside it)");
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

Expected<Scene> LoadScene(const std::filesystem::path& file, const SceneLoadOptions& options) {
  Expected<SceneSpec> spec = LoadSceneFile(file, options);
  if (!spec.ok()) return spec.error();
  return BuildScene(std::move(spec).value());
}

}  // namespace jointsynth
