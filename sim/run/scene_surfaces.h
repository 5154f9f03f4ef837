#pragma once
// Both bodies' display surfaces (sim/run/body_surfaces.h) at the scanned placement as STL files in
// world mm: what a segmentation of the scene's scan would give as two bone meshes. The OpenSim
// export attaches them to its bodies; the Python module's Scene.write_surfaces writes them.

#include <array>
#include <filesystem>
#include <string>

#include "sim/scene/scene.h"
#include "voxel/base/error.h"

namespace jointsynth {

/// A body name as a file and OpenSim component name: letters, digits, '_' and '-' kept, anything
/// else '_' ("body" when empty).
std::string SafeBodyName(const std::string& name);

/// The two file names WriteSceneSurfacesStl writes: SafeBodyName of each body + ".stl" (the moving
/// one gets "_moving" added when both names are the same).
std::array<std::string, 2> SceneSurfaceNames(const Scene& scene);

/// Writes dir/<fixed>.stl and dir/<moving>.stl (SceneSurfaceNames; welded, no degenerate triangles),
/// each atomically, creating dir. Returns their paths, fixed first. Errors name the file.
Expected<std::array<std::filesystem::path, 2>> WriteSceneSurfacesStl(const std::filesystem::path& dir, const Scene& scene);

}  // namespace jointsynth
