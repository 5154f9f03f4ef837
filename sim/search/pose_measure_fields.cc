#include "sim/search/pose_measure_fields.h"

namespace jointsynth {

std::vector<NamedMeasure> PoseMeasureFields(const PoseMeasures& m, bool solved) {
  // At a fixed y every pose has a volume and an area; a V0-solved pose has them only when feasible.
  const bool measured = !solved || m.feasible;
  const auto value = [](bool defined, double v) { return defined ? std::optional<double>(v) : std::nullopt; };
  std::vector<NamedMeasure> fields = {{"volume_mm3", value(measured, m.volume_mm3)},
                                      {"area_mm2", value(measured, m.area_mm2)}};
  if (!solved) return fields;
  const bool f = m.feasible;
  fields.push_back({"y_mm", value(f, m.pose[1])});
  fields.push_back({"y_contact_mm", value(f, m.y_contact_mm)});
  fields.push_back({"y_noncontact_mm", value(f, m.y_noncontact_mm)});
  fields.push_back({"D_mm", value(f, m.D_mm)});
  fields.push_back({"f", value(f, m.f)});
  fields.push_back({"overlap_evaluations", static_cast<double>(m.overlap_evaluations), true});
  fields.push_back({"bullet_sweeps", static_cast<double>(m.bullet_sweeps), true});
  return fields;
}

}  // namespace jointsynth
