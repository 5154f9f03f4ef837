#pragma once
// Internal to volume_io.cc: the ITK side of volume IO, behind plain types.
//
// Why a second file: ITK 5.2 (Debian) bundles its own Eigen 3.3.9 under itkeigen/, with the same
// namespace and include guards as the system Eigen 3.4 that our headers use. A translation unit
// that sees both does not compile, so ITK lives in volume_io_itk.cc, which never includes Eigen or
// any jointsynth header that does, and talks to volume_io.cc through these plain structs.
// Nothing outside volume_io.cc may include this header.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace jointsynth::itk_io {

/// The geometry of voxel/imaging/volume.h in plain arrays; direction is row-major (direction[3·r + c]).
struct RawGeometry {
  std::array<int, 3> dims{};
  std::array<double, 3> spacing_mm{};
  std::array<double, 3> origin_mm{};
  std::array<double, 9> direction{};
};

/// Each returns "" on success, or a one-line message (without the path) on failure.
/// `path` is a file or, for DICOM, a folder holding one series.
std::string ReadAsFloat(const std::string& path, RawGeometry* geometry, std::vector<float>* data);
std::string ReadAsDouble(const std::string& path, RawGeometry* geometry, std::vector<double>* data);

/// Writes a single-file image; the format follows the extension of `path`.
std::string WriteFloat(const RawGeometry& geometry, const float* data, const std::string& path);
std::string WriteUInt16(const RawGeometry& geometry, const uint16_t* data, const std::string& path);

/// Writes one 2D DICOM file per slice k to files[k] (one series, MR).
std::string WriteDicomInt16(const RawGeometry& geometry, const int16_t* data,
                            const std::vector<std::string>& files);

}  // namespace jointsynth::itk_io
