#pragma once
// An editing session of the segmentation studio, without any HTTP: the volume, the label map, the
// structure table, undo/redo, the ops journal (and its log file), and the validation of the
// studio's JSON requests. `jointsynth segment` replays a script through the same class, so a
// replayed ops log gives the interactive label map byte for byte.
//
// Undo/redo: every successful Apply is one undo step (even one that changed no voxel); a new Apply
// clears the redo stack. Undo with nothing to undo (or redo with nothing to redo) is a no-op that
// returns false; it is still journaled, so that a replay does the same.
// Not thread-safe: the HTTP layer serialises requests with a mutex.

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "voxel/base/error.h"
#include "voxel/segmentation/seg_script.h"
#include "voxel/segmentation/segmentation.h"
#include "voxel/segmentation/slice_display.h"
#include "voxel/imaging/volume.h"

namespace jointsynth {

/// The studio's display settings (POST /api/display). JSON, every key optional (defaults below):
///   {"colormap": {"kind": "ramp", "start": [r, g, b], "rate": [r, g, b]}
///             or {"kind": "spline", "points": [[t, r, g, b], ...]},
///    "window": [lo, hi] or null (auto), "shading": "constant"|"smooth",
///    "highlight": label (0: none), "highlight_gain": 0 … 1}
struct DisplaySettings {
  ColorMap colormap;
  bool auto_window = true;
  double window_lo = 0.0, window_hi = 1.0;
  Shading shading = Shading::kConstant;
  uint16_t highlight_label = 0;
  double highlight_gain = 0.5;
};
Expected<DisplaySettings> ParseDisplayRequest(std::string_view json);

/// GET /api/slice?plane=axial&index=40&width=512[&region=u0,v0,u1,v1]: the slice, the output
/// width (1 … 4096) and the magnified region in display coordinates (default: the whole slice).
struct SliceRequest {
  SlicePlane plane = SlicePlane::kAxial;
  int index = 0;
  int width_px = 512;
  std::vector<SliceRegion> zoom;  // empty or one region
};
Expected<SliceRequest> ParseSliceQuery(const std::vector<std::pair<std::string, std::string>>& params,
                                       const ImageGeometry& geometry);

class SegSession {
 public:
  /// Pre: labels has image's dims (see CheckCompatible). Structures are merged by label.
  SegSession(ScalarImage image, LabelImage labels, std::vector<Structure> structures);
  ~SegSession();
  SegSession(const SegSession&) = delete;
  SegSession& operator=(const SegSession&) = delete;

  /// Error when the label map's dims or data size differ from the image's.
  static Expected<bool> CheckCompatible(const ScalarImage& image, const LabelImage& labels);

  const ScalarImage& image() const { return image_; }
  const LabelImage& labels() const { return labels_; }
  const std::vector<Structure>& structures() const { return structures_; }
  /// Increases with every change of the label map or the structures.
  uint64_t revision() const { return revision_; }
  bool CanUndo() const { return !undo_.empty(); }
  bool CanRedo() const { return !redo_.empty(); }
  /// Every entry so far (FormatSegScript(journal()) replays the session).
  SegScript journal() const;

  /// Applies one tool; on failure nothing changes and nothing is journaled.
  Expected<SegmentationResult> Apply(const SegmentationOp& op);
  bool Undo();
  bool Redo();
  /// Adds or replaces (by label) a structure; validated (seg_script.h ValidateStructure).
  Expected<bool> SetStructure(const Structure& structure);
  /// Replays a script's entries in order. The error names the entry's line.
  Expected<bool> Replay(const SegScript& script, const std::string& file);

  /// Starts the ops log at `path`: writes the header (structures) and, from then on, appends every
  /// entry and flushes. Refuses an existing file unless overwrite.
  Expected<bool> OpenOpsLog(const std::string& path, bool overwrite);

  /// Parses and validates a studio request body (JSON) into an op:
  ///   {"tool": "grow", "plane": "axial"|"sagittal"|"coronal"|"3d", "structure": 4,
  ///    "seed": [i, j, k]}  or, instead of "seed", a click in a view:
  ///    "view": "axial", "slice": 40, "u": 10, "v": 20   (display coordinates, slice_display.h)
  ///   plus the tool's parameters: "radius_mm", "deviation", "statistics", "window", "lower",
  ///   "upper", "overwrite". Unknown keys, wrong types and out-of-range values are errors.
  Expected<SegmentationOp> ParseOpRequest(std::string_view json) const;
  /// {"label": 4, "name": "...", "color": [r, g, b], "alpha": a}; name may be left out for an existing label.
  Expected<Structure> ParseStructureRequest(std::string_view json) const;

 private:
  void Journal(const ScriptEntry& entry);
  void JournalStructure(const Structure& structure);

  ScalarImage image_;
  LabelImage labels_;
  std::vector<Structure> structures_;  // sorted by label
  std::vector<Structure> initial_structures_;
  struct Step {
    SegmentationOp op;
    std::vector<VoxelChange> changes;  // before-values; the after-value is op.label or 0
    std::vector<uint16_t> after;
  };
  std::vector<Step> undo_, redo_;
  std::vector<ScriptEntry> entries_;
  std::vector<Structure> structure_changes_;
  uint64_t revision_ = 0;
  std::FILE* log_ = nullptr;
};

}  // namespace jointsynth
