// Volume IO: checks, conversions and atomic writes. The ITK calls are in volume_io_itk.cc (see
// volume_io_itk.h for why they are in a separate translation unit).
#include "voxel/imaging/volume_io.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <type_traits>
#include <vector>

#include <zlib.h>

#include "voxel/base/atomic_file.h"
#include "voxel/imaging/volume_io_itk.h"

namespace jointsynth {
namespace {

namespace fs = std::filesystem;
using itk_io::RawGeometry;

Error FileError(const std::string& path, const std::string& message) {
  return Error{path, 0, "", message};
}

ImageGeometry FromRaw(const RawGeometry& r) {
  ImageGeometry g;
  for (int a = 0; a < 3; ++a) {
    g.dims[a] = r.dims[a];
    g.spacing_mm[a] = r.spacing_mm[a];
    g.origin_mm[a] = r.origin_mm[a];
    for (int b = 0; b < 3; ++b) g.direction(a, b) = r.direction[3 * a + b];
  }
  return g;
}

RawGeometry ToRaw(const ImageGeometry& g) {
  RawGeometry r;
  for (int a = 0; a < 3; ++a) {
    r.dims[a] = g.dims[a];
    r.spacing_mm[a] = g.spacing_mm[a];
    r.origin_mm[a] = g.origin_mm[a];
    for (int b = 0; b < 3; ++b) r.direction[3 * a + b] = g.direction(a, b);
  }
  return r;
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Single-file formats that ITK writes and that we can rename into place.
std::optional<Error> CheckWritable(const ImageGeometry& g, const std::string& path) {
  const std::string lower = Lower(fs::path(path).filename().string());
  bool known = false;
  for (const char* ext : {".nii", ".nii.gz", ".nrrd", ".mha"}) known |= EndsWith(lower, ext);
  if (!known) {
    if (EndsWith(lower, ".nhdr") || EndsWith(lower, ".mhd") || EndsWith(lower, ".hdr")) {
      return FileError(path, "cannot write a header + data file pair atomically; use .nii.gz, "
                             ".nrrd or .mha");
    }
    return FileError(path,
                     "unknown output format; expected .nii, .nii.gz, .nrrd, .seg.nrrd or .mha");
  }
  if (g.dims.minCoeff() < 1) return FileError(path, "cannot write an empty image");
  return std::nullopt;
}

template <class T>
Expected<bool> WriteAtomic(const Image<T>& image, const std::string& path) {
  JOINTSYNTH_DEMAND(static_cast<int64_t>(image.data.size()) == image.geometry.size());
  if (auto err = CheckWritable(image.geometry, path)) return *err;
  const fs::path tmp = TemporarySibling(path);  // keeps ".nii.gz" etc.: ITK picks the format by it
  {
    // Create the temporary file here first: an unwritable or missing folder is then our one-line
    // error, not the NIfTI library's unconditional message on stderr.
    std::FILE* probe = std::fopen(tmp.c_str(), "wb");
    if (!probe) {
      return FileError(path, std::string("cannot create the file: ") + std::strerror(errno));
    }
    std::fclose(probe);
  }
  std::string err;
  if constexpr (std::is_same_v<T, float>) {
    err = itk_io::WriteFloat(ToRaw(image.geometry), image.data.data(), tmp.string());
  } else {
    err = itk_io::WriteUInt16(ToRaw(image.geometry), image.data.data(), tmp.string());
  }
  if (!err.empty()) {
    DiscardTemporary(tmp);
    return FileError(path, err);
  }
  return CommitTemporary(tmp, path);
}

// A gzip file (.nii.gz) cut short can read "successfully" through ITK's NIfTI IO (the NIfTI
// library does not report a short gzread), so gzip files are checked here first:
//  - fast path: a NIfTI-1 stream's uncompressed length is vox_offset + voxels·bitpix/8; if the
//    gzip trailer's ISIZE (length mod 2³²) says exactly that, accept (a cut file ends in arbitrary
//    bytes, which match with probability 2⁻³²);
//  - otherwise decompress the whole stream once and require it to end properly (zlib checks the
//    trailer's CRC and length): slower, but exact, and it accepts unusual but intact files.
std::optional<uint64_t> NiftiStreamLength(gzFile gz) {
  unsigned char h[352];
  if (gzread(gz, h, sizeof h) != static_cast<int>(sizeof h)) return std::nullopt;
  int32_t sizeof_hdr;
  std::memcpy(&sizeof_hdr, h, 4);
  const bool swap = sizeof_hdr != 348;
  const auto i16 = [&](int off) {
    uint16_t v;
    std::memcpy(&v, h + off, 2);
    if (swap) v = static_cast<uint16_t>((v >> 8) | (v << 8));
    return static_cast<int16_t>(v);
  };
  const auto f32 = [&](int off) {
    uint32_t v;
    std::memcpy(&v, h + off, 4);
    if (swap) v = __builtin_bswap32(v);
    float f;
    std::memcpy(&f, &v, 4);
    return f;
  };
  if (swap && __builtin_bswap32(static_cast<uint32_t>(sizeof_hdr)) != 348) return std::nullopt;
  if (std::memcmp(h + 344, "n+1", 4) != 0) return std::nullopt;  // only single-file NIfTI-1
  const int ndim = i16(40);
  if (ndim < 1 || ndim > 7) return std::nullopt;
  uint64_t voxels = 1;
  for (int d = 1; d <= ndim; ++d) {
    const int n = i16(40 + 2 * d);
    if (n < 1) return std::nullopt;
    voxels *= static_cast<uint64_t>(n);
  }
  const int bitpix = i16(72);
  const float vox_offset = f32(108);
  if (bitpix <= 0 || bitpix % 8 || !(vox_offset >= 352)) return std::nullopt;
  return static_cast<uint64_t>(vox_offset) + voxels * static_cast<uint64_t>(bitpix / 8);
}

std::optional<Error> CheckGzipIntact(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  const uint64_t file_size = fs::file_size(path, ec);
  unsigned char magic[2] = {0, 0}, trailer[4] = {0, 0, 0, 0};
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    const size_t n = std::fread(magic, 1, 2, f);
    if (file_size >= 18 && std::fseek(f, -4, SEEK_END) == 0) {
      if (std::fread(trailer, 1, 4, f) != 4) std::memset(trailer, 0, sizeof trailer);
    }
    std::fclose(f);
    if (n != 2 || magic[0] != 0x1f || magic[1] != 0x8b) return std::nullopt;
  } else {
    return std::nullopt;  // ITK reports the unreadable file
  }
  gzFile gz = gzopen(path.c_str(), "rb");
  if (!gz) return FileError(path, "cannot open the gzip stream");
  const uint32_t isize = trailer[0] | (trailer[1] << 8) | (trailer[2] << 16) |
                         (static_cast<uint32_t>(trailer[3]) << 24);
  if (std::optional<uint64_t> length = NiftiStreamLength(gz);
      length && static_cast<uint32_t>(*length) == isize) {
    gzclose(gz);
    return std::nullopt;
  }
  gzrewind(gz);
  std::vector<char> buffer(1 << 20);
  int got = 0;
  while ((got = gzread(gz, buffer.data(), static_cast<unsigned>(buffer.size()))) > 0) {
  }
  int err = Z_OK;
  const char* what = gzerror(gz, &err);
  const std::string message = what && *what ? what : "read error";
  gzclose(gz);
  if (got < 0 || (err != Z_OK && err != Z_STREAM_END)) {
    return FileError(path, "corrupt or truncated gzip data (" + message + ")");
  }
  return std::nullopt;
}

// A MetaImage cut short also reads "successfully" through MetaIO (the missing voxels come back as
// whatever was in memory), so check the data size that its header announces: CompressedDataSize
// bytes when compressed, else DimSize · ElementNumberOfChannels · sizeof(ElementType), after the
// header (ElementDataFile = LOCAL) or in the named data file (plus HeaderSize, if given).
int MetaElementBytes(const std::string& type) {
  if (type == "MET_CHAR" || type == "MET_UCHAR") return 1;
  if (type == "MET_SHORT" || type == "MET_USHORT") return 2;
  if (type == "MET_INT" || type == "MET_UINT" || type == "MET_FLOAT") return 4;
  if (type == "MET_LONG_LONG" || type == "MET_ULONG_LONG" || type == "MET_DOUBLE") return 8;
  return 0;  // unknown here: leave the check to ITK
}

std::optional<Error> CheckMetaImageComplete(const std::string& path) {
  const std::string lower = Lower(path);
  if (!EndsWith(lower, ".mha") && !EndsWith(lower, ".mhd")) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;  // ITK reports the unreadable file
  bool compressed = false;
  long long compressed_size = -1, header_size = 0, channels = 1, voxels = 1;
  int element_bytes = 0;
  std::string line;
  for (int lines = 0; lines < 200 && std::getline(in, line); ++lines) {
    const size_t eq = line.find('=');
    if (eq == std::string::npos) return std::nullopt;  // not a MetaImage header: ITK decides
    std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    key.erase(key.find_last_not_of(" \t\r") + 1);
    value.erase(0, value.find_first_not_of(" \t"));
    value.erase(value.find_last_not_of(" \t\r") + 1);
    if (key == "CompressedData") compressed = Lower(value) == "true";
    if (key == "CompressedDataSize") compressed_size = std::atoll(value.c_str());
    if (key == "HeaderSize") header_size = std::atoll(value.c_str());
    if (key == "ElementNumberOfChannels") channels = std::atoll(value.c_str());
    if (key == "ElementType") element_bytes = MetaElementBytes(value);
    if (key == "DimSize") {
      std::istringstream dims(value);
      voxels = 1;
      for (long long d; dims >> d;) voxels *= d;
    }
    if (key != "ElementDataFile") continue;
    long long expected = compressed ? compressed_size : voxels * channels * element_bytes;
    if (expected <= 0 || header_size < 0) return std::nullopt;
    std::error_code ec;
    long long available = 0;
    if (Lower(value) == "local") {
      available = static_cast<long long>(fs::file_size(path, ec)) - static_cast<long long>(in.tellg());
    } else if (value.find('%') == std::string::npos && Lower(value) != "list") {
      const fs::path data = fs::path(path).parent_path() / value;
      const auto size = fs::file_size(data, ec);
      if (ec) return FileError(path, "cannot read its data file '" + data.string() + "'");
      available = static_cast<long long>(size) - header_size;
    } else {
      return std::nullopt;  // a list or pattern of slice files: ITK checks them
    }
    if (!ec && available < expected) {
      return FileError(path, "truncated: the header announces " + std::to_string(expected) +
                                 " bytes of voxel data, the file holds " + std::to_string(available));
    }
    return std::nullopt;
  }
  return std::nullopt;
}

std::optional<Error> CheckBeforeItk(const std::string& path) {
  if (auto err = CheckGzipIntact(path)) return err;
  return CheckMetaImageComplete(path);
}

}  // namespace

Expected<ScalarImage> ReadScalarImage(const std::string& path) {
  if (auto err = CheckBeforeItk(path)) return *err;
  RawGeometry raw;
  ScalarImage out;
  if (std::string err = itk_io::ReadAsFloat(path, &raw, &out.data); !err.empty()) {
    return FileError(path, err);
  }
  out.geometry = FromRaw(raw);
  return out;
}

Expected<LabelImage> ReadLabelImage(const std::string& path) {
  // Read as double (exact for every integer type up to 32 bits) and check each value here: a cast
  // to uint16 inside ITK would silently wrap negative or large labels and truncate fractions.
  if (auto err = CheckBeforeItk(path)) return *err;
  RawGeometry raw;
  std::vector<double> values;
  if (std::string err = itk_io::ReadAsDouble(path, &raw, &values); !err.empty()) {
    return FileError(path, err);
  }
  LabelImage out;
  out.geometry = FromRaw(raw);
  out.data.resize(values.size());
  for (size_t v = 0; v < values.size(); ++v) {
    const double x = values[v];
    if (!(x >= 0 && x <= 65535 && x == std::floor(x))) {
      const int64_t nx = out.geometry.dims.x(), ny = out.geometry.dims.y();
      const int64_t iv = static_cast<int64_t>(v);
      std::ostringstream msg;
      msg << "voxel (" << iv % nx << ", " << (iv / nx) % ny << ", " << iv / (nx * ny) << ") holds "
          << x << "; a label map needs integer labels 0 … 65535";
      return FileError(path, msg.str());
    }
    out.data[v] = static_cast<uint16_t>(x);
  }
  return out;
}

Expected<bool> WriteScalarImage(const ScalarImage& image, const std::string& path) {
  return WriteAtomic(image, path);
}

Expected<bool> WriteLabelImage(const LabelImage& image, const std::string& path) {
  return WriteAtomic(image, path);
}

Expected<bool> WriteDicomSeries(const ScalarImage& image, const std::string& folder) {
  const ImageGeometry& g = image.geometry;
  JOINTSYNTH_DEMAND(static_cast<int64_t>(image.data.size()) == g.size());
  if (g.dims.minCoeff() < 1) return FileError(folder, "cannot write an empty image");
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) return FileError(folder, "cannot create the folder: " + ec.message());
  if (!fs::is_empty(folder, ec)) return FileError(folder, "is not empty; expected a new folder");
  std::vector<int16_t> values(image.data.size());
  for (size_t v = 0; v < image.data.size(); ++v) {
    const double x = std::round(static_cast<double>(image.data[v]));
    values[v] = static_cast<int16_t>(std::clamp(x, -32768.0, 32767.0));
  }
  std::vector<std::string> files;
  for (int k = 0; k < g.dims.z(); ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "slice_%04d.dcm", k);
    files.push_back((fs::path(folder) / name).string());
  }
  if (std::string err = itk_io::WriteDicomInt16(ToRaw(g), values.data(), files); !err.empty()) {
    return FileError(folder, err);
  }
  return true;
}

}  // namespace jointsynth
