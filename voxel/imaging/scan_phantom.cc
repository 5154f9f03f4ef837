#include "voxel/imaging/scan_phantom.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "voxel/support/hash.h"
#include "voxel/support/parallel.h"

namespace jointsynth {
namespace {

// A standard normal deviate from (seed, index): two 53-bit uniforms and Box–Muller's cosine branch.
double Gaussian(uint64_t seed, uint64_t index) {
  const uint64_t a = SplitMix64(seed ^ SplitMix64(2 * index));
  const uint64_t b = SplitMix64(seed ^ SplitMix64(2 * index + 1));
  const double u1 = (static_cast<double>(a >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
  const double u2 = static_cast<double>(b >> 11) * 0x1.0p-53;          // [0, 1)
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace

uint16_t PhantomLabelAt(const PhantomAnatomy& an, const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = p - an.joint_centre_mm;  // relative to C
  const double r = q.norm();
  const double rho2 = q.x() * q.x() + q.y() * q.y();
  const double rtb = an.talus_bone_radius_mm;
  if (r <= rtb || (rho2 <= rtb * rtb && q.z() >= 0 && q.z() <= an.talus_height_mm)) {
    return kTalusBone;
  }
  if (r <= an.talus_cartilage_radius_mm && q.z() <= -an.talus_cartilage_below_mm) {
    return kTalusCartilage;
  }
  if (r > an.talus_cartilage_radius_mm && r <= an.fluid_radius_mm && q.z() <= -an.socket_depth_mm) {
    return kJointFluid;
  }
  const bool in_block = std::abs(q.x()) <= an.block_half_mm.x() &&
                        std::abs(q.y()) <= an.block_half_mm.y() &&
                        q.z() >= -an.block_depth_mm && q.z() <= -an.socket_depth_mm;
  if (in_block && r > an.fluid_radius_mm) {
    return r <= an.calcaneus_cartilage_radius_mm ? kCalcaneusCartilage : kCalcaneusBone;
  }
  return kPhantomBackground;
}

Expected<ScanPhantom> MakeScanPhantom(const PhantomOptions& o) {
  auto bad = [](const char* field, const std::string& what) {
    return Error{"", 0, field, what};
  };
  if (o.dims.minCoeff() < 1 || o.dims.maxCoeff() > 1024) {
    std::ostringstream msg;
    msg << "expected 1 … 1024 voxels per axis, got " << o.dims.transpose();
    return bad("dims", msg.str());
  }
  if (!(o.spacing_mm.minCoeff() > 0) || !o.spacing_mm.allFinite()) {
    std::ostringstream msg;
    msg << "expected spacings > 0 mm, got " << o.spacing_mm.transpose();
    return bad("spacing_mm", msg.str());
  }
  // Bounded so that every intensity stays finite in float32 (a sigma of 1e308 wrote ±inf).
  if (!(o.noise_sigma >= 0 && o.noise_sigma <= 1e6)) {
    std::ostringstream msg;
    msg << "expected a sigma 0 … 1e6, got " << o.noise_sigma;
    return bad("noise_sigma", msg.str());
  }
  if (!(o.bias_amplitude >= 0 && o.bias_amplitude < 1)) return bad("bias_amplitude", "expected 0 … <1");

  ImageGeometry g;
  g.dims = o.dims;
  g.spacing_mm = o.spacing_mm;
  g.origin_mm = -0.5 * o.spacing_mm.cwiseProduct((o.dims.cast<double>() - Eigen::Vector3d::Ones()));
  const Eigen::Vector3d half_fov = 0.5 * o.spacing_mm.cwiseProduct(o.dims.cast<double>());

  ScanPhantom out;
  out.image.geometry = g;
  out.labels.geometry = g;
  out.image.data.resize(g.size());
  out.labels.data.resize(g.size());
  ParallelFor(g.dims.z(), DefaultThreadCount(), [&](int, int64_t k64) {
    const int k = static_cast<int>(k64);
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i) {
        const Eigen::Vector3d p = g.IndexToWorld_mm(Eigen::Vector3d(i, j, k));
        const uint16_t label = PhantomLabelAt(o.anatomy, p);
        const double bias =
            1 + o.bias_amplitude * (0.3 * p.x() / half_fov.x() + 0.2 * p.y() / half_fov.y() +
                                    0.5 * p.z() / half_fov.z());
        const int64_t v = g.LinearIndex(i, j, k);
        const double value =
            o.mean[label] * bias + o.noise_sigma * Gaussian(o.seed, static_cast<uint64_t>(v));
        out.labels.data[v] = label;
        out.image.data[v] = static_cast<float>(value);
      }
  });
  return out;
}

}  // namespace jointsynth
