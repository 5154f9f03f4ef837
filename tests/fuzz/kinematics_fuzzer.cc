// The measured-kinematics reader (sim/invivo/kinematics.h, ParsePoseSeries): JMA text and
// `frame,m00..m33` CSV. On success every frame is a proper rigid transform (its rotation projected
// on SO(3)), with finite entries, a label and a file line; the orthonormality error met is within the
// documented tolerance.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "sim/invivo/kinematics.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const jointsynth::Expected<jointsynth::PoseSeries> series = jointsynth::ParsePoseSeries(text, "bone.txt");
  if (!series.ok()) {
    const std::string message = series.error().ToString();
    JOINTSYNTH_FUZZ_CHECK(!message.empty(), "an error has a message");
    JOINTSYNTH_FUZZ_CHECK(message.find('\n') == std::string::npos, "an error is one line");
    return 0;
  }
  JOINTSYNTH_FUZZ_CHECK(!series->X_LF.empty(), "an accepted series has frames");
  JOINTSYNTH_FUZZ_CHECK(series->frame_labels.size() == series->X_LF.size(), "a label per frame");
  JOINTSYNTH_FUZZ_CHECK(series->lines.size() == series->X_LF.size(), "a file line per frame");
  JOINTSYNTH_FUZZ_CHECK(series->max_orthonormality_error <= jointsynth::kKinematicsOrthonormalTol,
                        "the orthonormality error is within the tolerance");
  int previous_line = 0;
  for (size_t k = 0; k < series->X_LF.size(); ++k) {
    const Eigen::Matrix3d R = series->X_LF[k].linear();
    JOINTSYNTH_FUZZ_CHECK(series->X_LF[k].matrix().allFinite(), "finite entries");
    JOINTSYNTH_FUZZ_CHECK((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9,
                          "the rotation is orthonormal after projection");
    JOINTSYNTH_FUZZ_CHECK(std::abs(R.determinant() - 1.0) < 1e-9, "det R = +1");
    JOINTSYNTH_FUZZ_CHECK(series->lines[k] > previous_line, "file lines increase");
    previous_line = series->lines[k];
  }
  return 0;
}
