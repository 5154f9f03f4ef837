// Tests sim/search/pose_measure_fields.h on the worked example of docs/method.md#volume-constraint
// (scenes/two_cubes.toml from y = 3: y_c = 1.5, y_n = 2.0, D = 0.5, A = 1, f = 2; at the fixed
// y = 1.75 the overlap is Table 2's 1.124433 mm³): the names in their order, each value the struct's
// own, and undefined measures of an infeasible pose empty rather than NaN.
#include "sim/search/pose_measure_fields.h"

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim/scene/scene.h"

namespace jointsynth {
namespace {

std::vector<std::string> Names(const std::vector<NamedMeasure>& fields) {
  std::vector<std::string> names;
  for (const NamedMeasure& f : fields) names.emplace_back(f.name);
  return names;
}

PoseVector Pose(double x, double y) {
  PoseVector p = PoseVector::Zero();
  p[0] = x;
  p[1] = y;
  return p;
}

TEST(PoseMeasureFields, NamesValuesAndUndefinedMeasures) {
  Expected<Scene> scene = LoadScene(std::filesystem::path(JOINTSYNTH_SOURCE_DIR) / "scenes" / "two_cubes.toml");
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  const ContactModel model(*scene);
  ContactEvaluator evaluator(model);

  const PoseMeasures solved = evaluator.Evaluate(Pose(0, 3));
  ASSERT_TRUE(solved.feasible);
  const std::vector<NamedMeasure> fields = PoseMeasureFields(solved, true);
  EXPECT_EQ(Names(fields), (std::vector<std::string>{"volume_mm3", "area_mm2", "y_mm", "y_contact_mm", "y_noncontact_mm",
                                                      "D_mm", "f", "overlap_evaluations", "bullet_sweeps"}));
  const double accuracy = scene->spec.contact_volume.accuracy_mm;
  EXPECT_NEAR(*fields[1].value, 1.0, 1e-9);       // A
  EXPECT_NEAR(*fields[3].value, 1.5, accuracy);   // y_c
  EXPECT_NEAR(*fields[4].value, 2.0, accuracy);   // y_n
  EXPECT_NEAR(*fields[5].value, 0.5, 2 * accuracy);
  EXPECT_NEAR(*fields[6].value, 2.0, 0.01);
  EXPECT_EQ(*fields[6].value, solved.f);
  EXPECT_EQ(*fields[7].value, solved.overlap_evaluations);
  EXPECT_TRUE(fields[7].count && fields[8].count && !fields[6].count);

  const PoseMeasures fixed = evaluator.EvaluateAtFixedY(Pose(0, 1.75));
  const std::vector<NamedMeasure> at_fixed_y = PoseMeasureFields(fixed, false);
  EXPECT_EQ(Names(at_fixed_y), (std::vector<std::string>{"volume_mm3", "area_mm2"}));
  EXPECT_NEAR(*at_fixed_y[0].value, 1.124433, 1e-6);

  const PoseMeasures apart = evaluator.Evaluate(Pose(30, 3));  // the press meets nothing
  ASSERT_FALSE(apart.feasible);
  for (const NamedMeasure& f : PoseMeasureFields(apart, true)) {
    if (f.count) EXPECT_TRUE(f.value.has_value()) << f.name;
    else EXPECT_FALSE(f.value.has_value()) << f.name;
  }
}

}  // namespace
}  // namespace jointsynth
