#include "voxel/imaging/reformat.h"

#include <cmath>
#include <sstream>
#include <vector>

#include "voxel/support/parallel.h"

namespace jointsynth {
namespace {

Error AxesError(const std::string& text, const std::string& why) {
  return Error{"", 0, "axes", "'" + text + "': " + why + " (expected e.g. \"x,-z,y\")"};
}

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

// The old index of new voxel n, per axis: o[old_axis[a]] = flip[a] ? d − 1 − n[a] : n[a].
Eigen::Vector3i OldIndex(const AxesSpec& axes, const Eigen::Vector3i& old_dims,
                         const Eigen::Vector3i& n) {
  Eigen::Vector3i o;
  for (int a = 0; a < 3; ++a) {
    const int ax = axes.old_axis[a];
    o[ax] = axes.flip[a] ? old_dims[ax] - 1 - n[a] : n[a];
  }
  return o;
}

template <class T>
Image<T> ReformatT(const Image<T>& image, const AxesSpec& axes) {
  const ImageGeometry& g = image.geometry;
  JOINTSYNTH_DEMAND(static_cast<int64_t>(image.data.size()) == g.size());
  Image<T> out;
  out.geometry = ReformatGeometry(g, axes);
  out.data.resize(image.data.size());
  const Eigen::Vector3i& nd = out.geometry.dims;
  // The old linear index moves by a fixed stride per new index step: start + Σ n[a]·stride[a].
  const int64_t old_stride[3] = {1, g.dims.x(), static_cast<int64_t>(g.dims.x()) * g.dims.y()};
  int64_t stride[3];
  for (int a = 0; a < 3; ++a) {
    stride[a] = axes.flip[a] ? -old_stride[axes.old_axis[a]] : old_stride[axes.old_axis[a]];
  }
  const Eigen::Vector3i o0 = OldIndex(axes, g.dims, Eigen::Vector3i::Zero());
  const int64_t start = g.LinearIndex(o0.x(), o0.y(), o0.z());
  ParallelFor(nd.z(), DefaultThreadCount(), [&](int, int64_t k) {
    for (int j = 0; j < nd.y(); ++j) {
      const int64_t row_old = start + k * stride[2] + j * stride[1];
      T* row = out.data.data() + out.geometry.LinearIndex(0, j, static_cast<int>(k));
      for (int i = 0; i < nd.x(); ++i) row[i] = image.data[row_old + i * stride[0]];
    }
  });
  return out;
}

}  // namespace

std::string AxesSpec::ToString() const {
  std::string s;
  for (int a = 0; a < 3; ++a) {
    if (a) s += ",";
    if (flip[a]) s += "-";
    s += "xyz"[old_axis[a]];
  }
  return s;
}

Expected<AxesSpec> ParseAxesSpec(const std::string& text) {
  std::vector<std::string> tokens;
  std::stringstream in(text);
  for (std::string tok; std::getline(in, tok, ',');) tokens.push_back(Trim(tok));
  if (!text.empty() && text.back() == ',') tokens.push_back("");
  if (tokens.size() != 3) {
    return AxesError(text, "found " + std::to_string(tokens.size()) + " axes, need 3");
  }
  AxesSpec spec;
  bool used[3] = {false, false, false};
  for (int a = 0; a < 3; ++a) {
    std::string t = tokens[a];
    bool flip = false;
    if (!t.empty() && (t[0] == '-' || t[0] == '+')) {
      flip = t[0] == '-';
      t = t.substr(1);
    }
    int ax = -1;
    if (t == "x" || t == "X" || t == "i" || t == "I") ax = 0;
    if (t == "y" || t == "Y" || t == "j" || t == "J") ax = 1;
    if (t == "z" || t == "Z" || t == "k" || t == "K") ax = 2;
    if (ax < 0) return AxesError(text, "axis " + std::to_string(a + 1) + " is '" + tokens[a] +
                                           "', not one of x, y, z (optionally signed)");
    if (used[ax]) return AxesError(text, std::string("old axis ") + "xyz"[ax] + " is used twice");
    used[ax] = true;
    spec.old_axis[a] = ax;
    spec.flip[a] = flip;
  }
  return spec;
}

AxesSpec AxesTowardsLps(const ImageGeometry& geometry) {
  // Greedy on the largest |cosine|: pick the (index axis, world axis) pair with the largest
  // |direction(w, a)| first, then the best of the rest. For a permutation-like direction (any
  // scan within 45° of an axis-aligned one) this is the unique best match.
  const Eigen::Matrix3d& d = geometry.direction;
  JOINTSYNTH_DEMAND(std::abs(d.determinant()) > 1e-12);
  AxesSpec spec;
  bool index_used[3] = {false, false, false}, world_used[3] = {false, false, false};
  for (int step = 0; step < 3; ++step) {
    int best_w = -1, best_a = -1;
    double best = -1;
    for (int w = 0; w < 3; ++w)
      for (int a = 0; a < 3; ++a)
        if (!world_used[w] && !index_used[a] && std::abs(d(w, a)) > best) {
          best = std::abs(d(w, a));
          best_w = w;
          best_a = a;
        }
    world_used[best_w] = index_used[best_a] = true;
    spec.old_axis[best_w] = best_a;  // new axis best_w (world x/y/z) takes old index axis best_a
    spec.flip[best_w] = d(best_w, best_a) < 0;
  }
  return spec;
}

ImageGeometry ReformatGeometry(const ImageGeometry& g, const AxesSpec& axes) {
  ImageGeometry out;
  for (int a = 0; a < 3; ++a) {
    const int ax = axes.old_axis[a];
    out.dims[a] = g.dims[ax];
    out.spacing_mm[a] = g.spacing_mm[ax];
    out.direction.col(a) = axes.flip[a] ? Eigen::Vector3d(-g.direction.col(ax))
                                        : Eigen::Vector3d(g.direction.col(ax));
  }
  out.origin_mm =
      g.IndexToWorld_mm(OldIndex(axes, g.dims, Eigen::Vector3i::Zero()).cast<double>());
  return out;
}

ScalarImage ReformatImage(const ScalarImage& image, const AxesSpec& axes) {
  return ReformatT(image, axes);
}

LabelImage ReformatImage(const LabelImage& image, const AxesSpec& axes) {
  return ReformatT(image, axes);
}

}  // namespace jointsynth
