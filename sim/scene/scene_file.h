#pragma once
// Scene files (DESIGN §15): strict TOML in, SceneSpec (sim/scene_spec.h) out, and back.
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
#include <optional>
#include <string>
#include <string_view>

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

/// The same content as one JSON object (same keys, same units; "body" is an array), for run.json.
std::string SceneToJson(const SceneSpec& scene);

}  // namespace jointsynth
