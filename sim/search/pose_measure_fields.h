#pragma once
// The measures of one pose by name: the one list that `jointsynth contact --json` and the Python
// module's Scene.contact print, so that a measure added to PoseMeasures (a new criterion's) is added
// here once and appears in both.

#include <optional>
#include <string_view>
#include <vector>

#include "sim/search/contact_evaluator.h"

namespace jointsynth {

struct NamedMeasure {
  std::string_view name;         // with its unit: "volume_mm3", "D_mm", "f" (f = A/D, mm)
  std::optional<double> value;   // empty where the measure is undefined (an infeasible pose: never NaN)
  bool count = false;            // an integer count (evaluations), not a measure
};

/// The measures of `m` in a fixed order: volume_mm3 and area_mm2 (defined unless a V0-solved pose is
/// infeasible); when `solved` (the V0 search ran: ContactEvaluator::Evaluate) also y_mm,
/// y_contact_mm, y_noncontact_mm, D_mm and f (defined when feasible) and the counts
/// overlap_evaluations and bullet_sweeps. Feasibility and the reason are PoseMeasures' own fields.
std::vector<NamedMeasure> PoseMeasureFields(const PoseMeasures& m, bool solved);

}  // namespace jointsynth
