// See transforms_csv.h.
#include "sim/run/transforms_csv.h"
#include "voxel/support/format.h"
#include "voxel/support/input_file.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

namespace jointsynth {
namespace {
// "m" followed by the row and column digits of entry k of the row-major 4×4 matrix.
std::string MatrixColumn(int k) {
  std::string name = "m";
  name += static_cast<char>('0' + k / 4);
  name += static_cast<char>('0' + k % 4);
  return name;
}
}  // namespace

Expected<std::vector<StepTransform>> ReadTransformsCsv(const std::filesystem::path& file) {
  const auto error = [&](int line, const std::string& field, const std::string& message) {
    return Error{file.string(), line, field, message};
  };
  if (std::string problem = InputFileProblem(file, kMaxStateFileBytes, "transforms.csv file"); !problem.empty())
    return error(0, "", problem);
  std::ifstream in(file, std::ios::binary);
  if (!in) return error(0, "", "cannot open the file");
  std::string expected = "step";
  for (int k = 0; k < 16; ++k) {
    expected += ',';
    expected += MatrixColumn(k);
  }
  std::string line;
  if (!std::getline(in, line)) return error(1, "", "empty file; expected the header " + expected);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != expected) return error(1, "", "unexpected header; expected " + expected);
  std::vector<StepTransform> out;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto fields = std::count(line.begin(), line.end(), ',') + 1;
    if (fields != 17) return error(line_no, "", "expected 17 fields, got " + std::to_string(fields));
    std::vector<double> v;
    std::stringstream row(line);
    std::string field;
    while (std::getline(row, field, ',')) {
      std::istringstream ss(field);
      ss.imbue(std::locale::classic());
      double d = 0;
      const std::string column = v.empty() ? std::string("step") : MatrixColumn(static_cast<int>(v.size()) - 1);
      if (!(ss >> d) || !(ss >> std::ws).eof() || !std::isfinite(d))
        return error(line_no, column, "expected a finite number, got '" + field + "'");
      v.push_back(d);
    }
    if (v.size() != 17) return error(line_no, "m33", "empty value");
    Eigen::Matrix4d M;
    for (int k = 0; k < 16; ++k) M(k / 4, k % 4) = v[1 + k];
    if (M.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) return error(line_no, "m30", "the last row must be 0,0,0,1");
    const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 || R.determinant() < 0)
      return error(line_no, "m00", "the rotation is not orthonormal (a rigid motion was expected)");
    // The steps of a path come in one direction, each once (a duplicated or reordered row is an edit).
    if (out.size() >= 1) {
      const double last = out.back().step;
      const double before = out.size() >= 2 ? out[out.size() - 2].step : last;
      if (v[0] == last || (out.size() >= 2 && (v[0] > last) != (last > before)))
        return error(line_no, "step", "step " + FormatDouble(v[0]) + " after " + FormatDouble(last) +
                                          "; expected each step once, in the path's order");
    }
    StepTransform t;
    t.step = v[0];
    t.motion_W.matrix() = M;
    out.push_back(t);
  }
  return out;
}

}  // namespace jointsynth
