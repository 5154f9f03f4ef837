// See kinematics.h.
#include "sim/invivo/kinematics.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>

#include <Eigen/SVD>

namespace jointsynth {
namespace {

// "m" followed by the row and column digits of entry k of the row-major 4×4 matrix.
std::string MatrixField(int k) {
  std::string name = "m";
  name += static_cast<char>('0' + k / 4);
  name += static_cast<char>('0' + k % 4);
  return name;
}

std::string CsvHeader() {
  std::string header = "frame";
  for (int k = 0; k < 16; ++k) {
    header += ',';
    header += MatrixField(k);
  }
  return header;
}

std::string Trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> SplitCommas(const std::string& line) {
  std::vector<std::string> fields;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    fields.push_back(Trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return fields;
}

// A finite decimal number, the whole field (no locale, no trailing text).
bool ParseFinite(const std::string& text, double& out) {
  if (text.empty()) return false;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (*begin == '+') ++begin;  // from_chars does not take a leading '+'
  const auto [ptr, ec] = std::from_chars(begin, end, out);
  return ec == std::errc() && ptr == end && std::isfinite(out);
}

}  // namespace

Eigen::Matrix3d ProjectToRotation(const Eigen::Matrix3d& m) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d(2, 2) = -1;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

Expected<PoseSeries> ParsePoseSeries(const std::string& text, const std::filesystem::path& file) {
  const auto error = [&](int line, const std::string& field, const std::string& message) {
    return Error{file.string(), line, field, message};
  };
  PoseSeries series;
  series.file = file;
  // A UTF-8 byte order mark (spreadsheets write one) is an encoding mark, not part of the first field.
  std::istringstream in(text.rfind("\xEF\xBB\xBF", 0) == 0 ? text.substr(3) : text);
  std::string line;
  int line_no = 0;
  bool first = true;
  long long previous_frame = 0;
  const std::string header = CsvHeader();
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (Trim(line).empty()) continue;
    if (first) {
      first = false;
      if (Trim(line).rfind("frame", 0) == 0) {
        // A CSV: the header must be exactly frame,m00,...,m33.
        std::string compact;
        for (const std::string& f : SplitCommas(line)) {
          if (!compact.empty()) compact += ',';
          compact += f;
        }
        if (compact != header) return error(line_no, "columns", "unexpected header; expected " + header);
        series.format = KinematicsFormat::kCsv;
        continue;
      }
      double number = 0;
      const std::string first_field = SplitCommas(line)[0];
      if (!ParseFinite(first_field, number))
        return error(line_no, "columns",
                     "expected the CSV header " + header + ", or a JMA line of 16 numbers; got '" +
                         first_field.substr(0, 40) + (first_field.size() > 40 ? "…" : "") + "' first");
      series.format = KinematicsFormat::kJma;
    }
    const std::vector<std::string> fields = SplitCommas(line);
    const bool csv = series.format == KinematicsFormat::kCsv;
    const size_t expected = csv ? 17 : 16;
    if (fields.size() != expected)
      return error(line_no, "columns",
                   "expected " + std::to_string(expected) + " comma-separated values (" +
                       (csv ? "frame and a row-major 4x4" : "a row-major 4x4") + "), got " +
                       std::to_string(fields.size()));
    const size_t offset = csv ? 1 : 0;
    std::string label = std::to_string(series.X_LF.size() + 1);
    if (csv) {
      // The frame numbers: whole numbers >= 0, each greater than the one before (so unique), which
      // MeasuredMotions pairs across the two files.
      long long frame = -1;
      const std::string& f = fields[0];
      const auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), frame);
      if (f.empty() || ec != std::errc() || ptr != f.data() + f.size() || frame < 0)
        return error(line_no, "frame", "expected a whole frame number >= 0, got '" + f.substr(0, 40) + "'");
      if (!series.X_LF.empty() && frame <= previous_frame)
        return error(line_no, "frame", "frame " + f + " after frame " + std::to_string(previous_frame) +
                                           "; expected increasing frame numbers, each once");
      previous_frame = frame;
      label = f;
    }
    Eigen::Matrix4d m;
    for (int k = 0; k < 16; ++k) {
      double v = 0;
      if (!ParseFinite(fields[offset + k], v))
        return error(line_no, MatrixField(k), "expected a finite number, got '" + fields[offset + k] + "'");
      m(k / 4, k % 4) = v;
    }
    for (int r = 0; r < 3; ++r)
      if (std::abs(m(r, 3)) > kMaxLabTranslationMm) {
        std::ostringstream msg;
        msg << "a translation of " << m(r, 3) << " mm is more than " << kMaxLabTranslationMm
            << " mm (100 m) from the lab's origin; expected millimetres";
        return error(line_no, MatrixField(4 * r + 3), msg.str());
      }
    if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
      return error(line_no, "m30", "the last row must be 0,0,0,1 (a rigid transform)");
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    const double ortho = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (ortho > kKinematicsOrthonormalTol) {
      std::ostringstream msg;
      msg << "the rotation is not orthonormal: |R^T R - I| = " << ortho << " exceeds "
          << kKinematicsOrthonormalTol;
      return error(line_no, "m00", msg.str());
    }
    if (r.determinant() <= 0) return error(line_no, "m00", "the rotation is a reflection (det R <= 0)");
    series.max_orthonormality_error = std::max(series.max_orthonormality_error, ortho);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = ProjectToRotation(r);
    X.translation() = m.topRightCorner<3, 1>();
    series.X_LF.push_back(X);
    series.frame_labels.push_back(label);
    series.lines.push_back(line_no);
  }
  if (series.X_LF.empty())
    return error(line_no == 0 ? 1 : line_no, "", first ? "empty file; expected one 4x4 pose per line"
                                                       : "no frames after the header");
  return series;
}

Expected<PoseSeries> ReadPoseSeries(const std::filesystem::path& file) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(file, ec);
  if (ec || !std::filesystem::exists(status)) return Error{file.string(), 0, "", "no such file"};
  if (!std::filesystem::is_regular_file(status))
    return Error{file.string(), 0, "", "not a regular file (a folder, device or pipe); expected a kinematics file"};
  const std::uintmax_t bytes = std::filesystem::file_size(file, ec);
  if (ec) return Error{file.string(), 0, "", "cannot read the file size: " + ec.message()};
  if (bytes > kMaxKinematicsFileBytes)
    return Error{file.string(), 0, "",
                 "the file is " + std::to_string(bytes) + " bytes; kinematics files are limited to 64 MiB"};
  std::ifstream in(file, std::ios::binary);
  if (!in) return Error{file.string(), 0, "", "cannot open the file"};
  std::string text(static_cast<size_t>(bytes), '\0');
  in.read(text.data(), static_cast<std::streamsize>(bytes));
  if (in.gcount() != static_cast<std::streamsize>(bytes)) return Error{file.string(), 0, "", "cannot read the file"};
  return ParsePoseSeries(text, file);
}

Eigen::Matrix4d BodyFileToWorld(const BodySpec& body) {
  if (const auto* mesh = std::get_if<MeshSource>(&body.source)) return mesh->file_to_world;
  return Eigen::Matrix4d::Identity();
}

Expected<std::vector<MeasuredFrame>> MeasuredMotions(const Scene& scene, const PoseSeries& fixed,
                                                     const PoseSeries& moving) {
  if (fixed.X_LF.size() != moving.X_LF.size()) {
    const int line = moving.lines.empty() ? 0 : moving.lines.back();
    return Error{moving.file.string(), line, "frames",
                 std::to_string(moving.X_LF.size()) + " frames, but the fixed body's " + fixed.file.string() +
                     " has " + std::to_string(fixed.X_LF.size()) + "; expected one pose per frame in each"};
  }
  const Eigen::Matrix4d M_C = BodyFileToWorld(scene.spec.FixedBody());
  const Eigen::Matrix4d M_T = BodyFileToWorld(scene.spec.MovingBody());
  const Eigen::Matrix4d M_T_inv = M_T.inverse();
  std::vector<MeasuredFrame> frames;
  frames.reserve(moving.X_LF.size());
  for (size_t k = 0; k < moving.X_LF.size(); ++k) {
    const bool labelled = k < fixed.frame_labels.size() && k < moving.frame_labels.size();
    if (labelled && fixed.frame_labels[k] != moving.frame_labels[k])
      return Error{moving.file.string(), k < moving.lines.size() ? moving.lines[k] : 0, "frame",
                   "frame " + moving.frame_labels[k] + " here, but frame " + fixed.frame_labels[k] +
                       (k < fixed.lines.size() ? " on line " + std::to_string(fixed.lines[k]) : std::string()) +
                       " of the fixed body's " + fixed.file.string() + "; expected the same frames in both files"};
    const Eigen::Vector3d t_C =
        (fixed.X_LF[k].inverse(Eigen::Isometry) * moving.X_LF[k]).translation();  // talus in calcaneus, mm
    if (!(t_C.norm() <= kMaxRelativeTranslationMm)) {
      std::ostringstream msg;
      msg << "frame " << (k < moving.frame_labels.size() ? moving.frame_labels[k] : std::to_string(k + 1))
          << ": the moving bone is " << t_C.norm()
          << " mm from the fixed bone (in its file coordinates); expected at most " << kMaxRelativeTranslationMm
          << " mm (1 m) for two bones of one joint (metres instead of millimetres?)";
      return Error{moving.file.string(), k < moving.lines.size() ? moving.lines[k] : 0, "m03", msg.str()};
    }
    const Eigen::Matrix4d product =
        M_C * fixed.X_LF[k].inverse(Eigen::Isometry).matrix() * moving.X_LF[k].matrix() * M_T_inv;
    const Eigen::Matrix3d r = product.topLeftCorner<3, 3>();
    const double ortho = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (ortho > 1e-6 || r.determinant() <= 0)
      return Error{moving.file.string(), moving.lines[k], "m00",
                   "the relative motion on the fixed body is not rigid: the scene scales the two bodies' "
                   "meshes differently (mesh.transform); expected one scale for both"};
    MeasuredFrame frame;
    frame.label = moving.frame_labels[k];
    frame.motion_W.linear() = ProjectToRotation(r);
    frame.motion_W.translation() = product.topRightCorner<3, 1>();
    frame.pose = WorldMotionToPose(frame.motion_W, scene.origin_W_mm, scene.R_WN);
    frames.push_back(std::move(frame));
  }
  return frames;
}

}  // namespace jointsynth
