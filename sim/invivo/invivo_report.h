#pragma once
// What an in-vivo comparison shows people (sim/invivo/invivo.h computes it; WriteInvivoFolder calls
// these): the predictions in the joint coordinates (sim/scene/joint_coordinates.h), the plots, and
// DIR/index.html, verdict first.
//  - dofs.svg/png: the six joint coordinates against the measured stepped value: the measured frames
//    as markers, the model (the synthesised path) as a line, no coupling and the fixed axis as
//    lines; one legend across the page (a marker for the measured frames, a line for each line);
//  - f.svg/png: the synthesised criterion along the path against the same criterion V0-solved at
//    each measured pose, with the criterion's unit;
//  - index.html: the verdict (the model against both baselines, with the measured-function bound),
//    the table of errors (rotation, translation, and each joint coordinate's RMSE), the plots, what
//    was compared (frames, the measured and the path's range) and the files.

#include <array>
#include <filesystem>
#include <vector>

#include "sim/invivo/invivo.h"
#include "voxel/base/error.h"

namespace jointsynth {

/// The RMSE of each joint coordinate (predicted − measured; degrees, then mm) over the frames where
/// `which` has a prediction; NaN when there is none.
std::array<double, 6> JointCoordinateRmse(const Scene& scene, const std::vector<InvivoFrame>& frames,
                                          FramePrediction InvivoFrame::*which);

/// Writes dir/dofs.svg, dofs.png, f.svg and f.png and returns them. Errors: PLplot's (file named).
Expected<std::vector<std::filesystem::path>> WriteInvivoPlots(const std::filesystem::path& dir, const Scene& scene,
                                                              const InvivoResult& result);

/// index.html's text; `present(rel)` says which of dir's files were written.
std::string InvivoIndexHtml(const Scene& scene, const InvivoResult& result, const InvivoRunInfo& info,
                            const std::function<bool(const std::string&)>& present);

}  // namespace jointsynth
