#include "sim/search/press_v0.h"

#include <string>

#include "sim/search/contact_evaluator.h"

namespace jointsynth {

Expected<PressMeasurement> MeasurePressV0(const Scene& scene, double press_past_contact_mm) {
  JOINTSYNTH_DEMAND(press_past_contact_mm > 0);
  ContactModel model(scene);
  // The V0 search with a vanishing V0 and the thesis's first touch (noncontact_fraction 0): its
  // y_noncontact is the first-overlap boundary, bisected between the last V = 0 and the first V > 0.
  model.volume_options.v0_mm3 = 1e-12;
  model.volume_options.noncontact_fraction = 0;
  model.volume_options.volume_tolerance = 0;
  // First touch by the plain stepping search of docs/method.md#volume-constraint (Newton needs a volume tolerance).
  if (model.method.press == PressSolve::kV0Newton) model.method.press = PressSolve::kV0Stepping;
  model.volume_options.accuracy_mm = 1e-3;
  ContactEvaluator evaluator(model);
  const PoseMeasures touch = evaluator.Evaluate(PoseVector::Zero());
  if (!touch.feasible)
    return Error{"", 0, "--moving",
                 "pressing the moving bone along -superior from the scanned pose: " + touch.reason +
                     " (" + std::to_string(model.volume_options.maximum_mm) + " mm); check --superior and the bones"};
  PressMeasurement m;
  m.first_overlap_mm = -touch.y_noncontact_mm;
  m.press_mm = m.first_overlap_mm + press_past_contact_mm;
  PoseVector pressed = PoseVector::Zero();
  pressed[1] = -m.press_mm;
  m.volume_mm3 = evaluator.Overlap_mm3(pressed);
  m.overlap_evaluations = touch.overlap_evaluations + 1;
  return m;
}

}  // namespace jointsynth
