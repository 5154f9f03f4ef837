#pragma once
// TriangleMesh: an indexed triangle mesh in some frame (named by the variable holding it, e.g.
// `surface_G` in a grid frame, `talus_W` in world mm). Used by marching cubes, mesh import, export
// and rendering. Triangles are counter-clockwise seen from outside: the normal
// (v1 − v0) × (v2 − v0) points out of the body.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace jointsynth {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;             // V×3 positions, mm
  std::vector<std::array<int32_t, 3>> triangles;     // F×3 vertex indices
  std::vector<float> vertex_scalar;                  // optional: empty, or one value per vertex
};

}  // namespace jointsynth
