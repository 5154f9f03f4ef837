#include "sim/run/scene_surfaces.h"

#include <cctype>

#include "sim/run/body_surfaces.h"
#include "sim/search/contact_evaluator.h"
#include "voxel/geometry/mesh_clean.h"
#include "voxel/geometry/surface_io.h"

namespace jointsynth {

std::string SafeBodyName(const std::string& name) {
  std::string out = name.empty() ? "body" : name;
  for (char& c : out)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) c = '_';
  return out;
}

std::array<std::string, 2> SceneSurfaceNames(const Scene& scene) {
  const std::string fixed = SafeBodyName(scene.fixed.name());
  std::string moving = SafeBodyName(scene.moving.name());
  if (moving == fixed) moving += "_moving";
  return {fixed + ".stl", moving + ".stl"};
}

Expected<std::array<std::filesystem::path, 2>> WriteSceneSurfacesStl(const std::filesystem::path& dir, const Scene& scene) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Error{dir.string(), 0, "", "cannot create the folder: " + ec.message()};
  const BodySurfaces surfaces(scene.fixed, scene.moving, ThesisAreaOptions(scene.spec),
                              scene.spec.motion.area_over == AreaOver::kMoving);
  const std::array<std::string, 2> names = SceneSurfaceNames(scene);
  const TriangleMesh* meshes[2] = {&surfaces.fixed_G(), &surfaces.moving_G()};
  const Eigen::Isometry3d X_WB[2] = {surfaces.X_WFixed(), surfaces.X_WMoving(Eigen::Isometry3d::Identity())};
  std::array<std::filesystem::path, 2> files;
  for (int b = 0; b < 2; ++b) {
    TriangleMesh world = CleanMesh(*meshes[b]).mesh;
    for (Eigen::Vector3d& v : world.vertices) v = X_WB[b] * v;
    files[b] = dir / names[b];
    Expected<SurfaceWriteInfo> ok = WriteStl(files[b].string(), world);
    if (!ok.ok()) return ok.error();
  }
  return files;
}

}  // namespace jointsynth
