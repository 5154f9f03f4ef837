#pragma once
// The segmentation ops script: a TOML list of tool applications that `jointsynth segment` replays
// and that the studio appends to as the user works (its ops log). Replaying a studio's log gives
// the studio's label map byte for byte (both go through SegSession, voxel/segmentation/seg_session.h).
//
//   version = 1
//
//   [[structure]]              # optional; without any, DefaultStructures() (voxel/segmentation/segmentation.h)
//   label = 4                  # 1 … 65535
//   name  = "talus cartilage"  # one line
//   color = [0.3, 0.9, 0.3]    # RGB in [0, 1]
//   alpha = 0.5                # blending opacity in [0, 1]
//   # A later [[structure]] with the same label replaces the earlier one (the studio appends one
//   # when the user changes a colour); a script that lists structures uses only those.
//
//   [[op]]
//   tool = "grow"              # paint | grow | grow_distance | grow_threshold | undo | redo
//   plane = "sagittal"         # sagittal | coronal | axial | 3d
//   slice = 40                 # optional; must equal seed[fixed axis]; not allowed with "3d"
//   seed = [40, 100, 120]      # voxel index ijk
//   structure = 4              # a label value, or a structure's name
//   deviation = 2.0            # grow, grow_distance: s
//   statistics = "window"      # grow, grow_distance: "window" or "marked"
//   window = 2                 # statistics = "window": half-width w in voxels
//   radius_mm = 3.0            # paint, grow_distance
//   lower = 100.0              # grow_threshold
//   upper = 200.0              # grow_threshold
//   overwrite = false          # may relabel other structures
//
// "undo" and "redo" entries take no other keys. Keys a tool does not use are errors, as are unknown
// keys; missing parameters take SegmentationOp's defaults. Numbers are written in their shortest
// round-trip form, so a written script reads back to the same doubles. Errors carry the file, the
// line and the field: `ops.toml:12: op[3].radius_mm: expected a number > 0`.

#include <string>
#include <string_view>
#include <vector>

#include "voxel/base/error.h"
#include "voxel/segmentation/segmentation.h"

namespace jointsynth {

/// The format above, as `jointsynth segment --help` prints it (and the README's "Segmentation ops
/// scripts" section shows).
inline constexpr const char* kSegScriptFormatHelp =
    "Ops script format (TOML):\n"
    "  version = 1\n"
    "  [[structure]]              # optional; without any, the default structures\n"
    "  label = 4                  # 1 ... 65535\n"
    "  name  = \"talus cartilage\"  # one line\n"
    "  color = [0.3, 0.9, 0.3]    # RGB in [0, 1]\n"
    "  alpha = 0.5                # blending opacity in [0, 1]\n"
    "  [[op]]                     # one per tool application, replayed in order\n"
    "  tool = \"grow\"              # paint | grow | grow_distance | grow_threshold | undo | redo\n"
    "  plane = \"sagittal\"         # sagittal | coronal | axial | 3d\n"
    "  slice = 40                 # optional; must equal seed[fixed axis]; not with \"3d\"\n"
    "  seed = [40, 100, 120]      # voxel index i, j, k\n"
    "  structure = 4              # a label value, or a structure's name\n"
    "  deviation = 2.0            # grow, grow_distance\n"
    "  statistics = \"window\"      # grow, grow_distance: \"window\" or \"marked\"\n"
    "  window = 2                 # statistics = \"window\": half-width in voxels\n"
    "  radius_mm = 3.0            # paint, grow_distance\n"
    "  lower = 100.0              # grow_threshold\n"
    "  upper = 200.0              # grow_threshold\n"
    "  overwrite = false          # may relabel other structures\n"
    "\"undo\" and \"redo\" take no other keys; a key a tool does not use is an error. A later\n"
    "[[structure]] with the same label replaces the earlier one. A studio session's --ops-log is\n"
    "such a script.\n";

struct ScriptEntry {
  enum class Kind { kApply, kUndo, kRedo };
  Kind kind = Kind::kApply;
  SegmentationOp op;  // kApply only
  int line = 0;       // source line when read from a file (0 otherwise)
};

struct SegScript {
  std::vector<Structure> structures;  // merged by label, sorted by label
  std::vector<ScriptEntry> entries;
};

/// Parses script text; `file` names it in errors.
Expected<SegScript> ParseSegScript(std::string_view text, const std::string& file);
Expected<SegScript> ReadSegScript(const std::string& path);

/// "version = 1" and the structure tables.
std::string FormatScriptHeader(const std::vector<Structure>& structures);
/// One [[structure]] table.
std::string FormatStructure(const Structure& structure);
/// One [[op]] table (with a leading blank line), writing only the keys the tool uses.
std::string FormatScriptEntry(const ScriptEntry& entry);
/// The whole script.
std::string FormatSegScript(const SegScript& script);

/// Checks a structure (label ≥ 1, one-line non-empty name, colour and α in [0, 1]).
Expected<bool> ValidateStructure(const Structure& structure);

}  // namespace jointsynth
