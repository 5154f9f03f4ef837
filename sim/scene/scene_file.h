#pragma once
// Scene files (docs/scenes.md): strict TOML in, SceneSpec (sim/scene/scene_spec.h) out, and back.
//
// Reading is strict. An unknown key or section, a wrong type, a missing required key or a bad value is
// an Error{file, line, field, message} that prints as one line, saying what was found and what was
// expected:
//   scenes/x.toml:14: body[1].center_mm: expected 3 numbers, got 2
// `field` is the dotted key path; bodies are counted from 0 in file order (body[0] is the first
// [[body]]). `line` is the line of the offending key or value (of the enclosing table for a missing
// key; 1 for a missing top-level key).
//
// Numbers: an integer is accepted where a float is expected; a float is never accepted where an
// integer is (lattice, box, samples, perimeter, max_iterations, label, version). inf and nan are
// rejected everywhere. Lengths in the file are mm, angles degrees; SceneSpec holds mm and radians
// (the conversion happens here, once).
//
// Paths (`labels.file`, `mesh.file`): a leading `${JOINTSYNTH_DATA}` expands to
// SceneLoadOptions::data_dir, else to the environment variable JOINTSYNTH_DATA (an error naming the
// field when neither is set); a relative path then resolves against the scene file's folder (a
// relative data_dir against the current directory). Stored paths are absolute and lexically normal.
// Whether the files exist is not checked here (the body builder does).
//
// scenes/README.md is the user's reference for every key, its unit, default and meaning.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sim/scene/scene_spec.h"
#include "voxel/base/error.h"

namespace jointsynth {

struct SceneLoadOptions {
  /// `--data DIR`: what `${JOINTSYNTH_DATA}` expands to. nullopt: the environment variable.
  std::optional<std::filesystem::path> data_dir;
  /// Replaces the file's `method` key (as if it said so), before the sections' own keys apply:
  /// `jointsynth compare` runs one scene with both methods this way.
  std::optional<Method> method;
};

/// Reads and checks the scene file. Errors name `file` as given (relative stays relative); an
/// unreadable file is an Error with line 0.
Expected<SceneSpec> LoadSceneFile(const std::filesystem::path& file, const SceneLoadOptions& options = {});

/// The same for a scene held in memory. `file_for_messages` names it in errors, becomes
/// SceneSpec::file, and its folder is where relative paths resolve (the current directory when it
/// has none).
Expected<SceneSpec> ParseSceneString(std::string_view toml, const std::filesystem::path& file_for_messages,
                                     const SceneLoadOptions& options = {});

/// The fully resolved scene as TOML: every key, defaults included (the lattice, step_mm, every free
/// DOF's gradient_step, the mesh transform as a matrix), in file units (mm, degrees) with absolute
/// paths. Parsing it again and printing gives the identical text. Pre: `scene` came from the parser.
std::string PrintSceneToml(const SceneSpec& scene);

/// How PrintSceneToml lays out a scene that is meant to be read and kept (`jointsynth joint-scene`)
/// rather than checked: chosen keys only, comments saying where each value came from, portable paths.
/// The default options give exactly PrintSceneToml(scene).
struct ScenePrintOptions {
  /// Comment lines at the top, each printed as "# " + line (empty lines as "#"). Empty: the
  /// fully-resolved scene's own two-line header.
  std::vector<std::string> header;
  /// Only these keys, as dotted paths without body indices ("method", "body.mesh.file", "frame",
  /// "contact_volume.v0_mm3"); a key prints when it or a table above it is listed, and a table when
  /// any key in it prints. Empty: every key (the fully-resolved scene).
  std::vector<std::string> keys;
  /// "body[1].origin" or "frame.vertical": "  # text" after that key's line. A section's name
  /// ("frame", "body[0]"): "# text" lines (split at '\n') above its [header].
  std::map<std::string, std::string> comments;
  /// File paths under this folder print as "${JOINTSYNTH_DATA}/...", so that the scene reads on any
  /// machine with `--data` or the environment variable; other paths print as stored (absolute).
  std::optional<std::filesystem::path> data_dir;
};

/// `file` as "${JOINTSYNTH_DATA}/rest" when it lies under `data_dir` (lexically, or through
/// links), else as given: the portable spelling of a scene path.
std::string PortableScenePath(const std::filesystem::path& file, const std::filesystem::path& data_dir);

/// PrintSceneToml laid out by `options`. Parsing the text (with data_dir as --data) gives back the
/// printed keys' values; the keys left out take their defaults.
std::string PrintSceneToml(const SceneSpec& scene, const ScenePrintOptions& options);

/// The same content as one JSON object (same keys, same units; "body" is an array), for run.json.
std::string SceneToJson(const SceneSpec& scene);

}  // namespace jointsynth
