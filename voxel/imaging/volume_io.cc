// Volume IO: checks, conversions and atomic writes. The ITK calls are in volume_io_itk.cc (see
// volume_io_itk.h for why they are in a separate translation unit).
#include "voxel/imaging/volume_io.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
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

#include "voxel/support/atomic_file.h"
#include "voxel/support/format.h"
#include "voxel/imaging/volume_io_itk.h"

namespace jointsynth {
namespace {

namespace fs = std::filesystem;
using itk_io::RawGeometry;

Error FileError(const std::string& path, const std::string& message) {
  return Error{path, 0, "", message};
}

Error FieldError(const std::string& path, const std::string& field, const std::string& message) {
  return Error{path, 0, field, message};
}

// NIfTI-1 holds the origin and spacing as float32 (qoffset, srow, pixdim): the double of the
// shortest decimal that reads back to the same float (volume_io.h). A value that is not a float
// (ITK derived it from the qform's rotation or the sform's columns) is kept.
double FromFloatField(double v) {
  const float f = static_cast<float>(v);
  if (static_cast<double>(f) != v || !std::isfinite(f)) return v;
  char text[48];
  const auto printed = std::to_chars(text, text + sizeof text, f);
  double out = v;
  std::from_chars(text, printed.ptr, out);
  return out;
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

std::optional<Error> CheckWritten(const std::string& path);

// Deflate in chunks, so that a volume of more than 4 GiB needs no single 32-bit length. `gzip`: the
// gzip wrapper (RFC 1952, zlib's default header: mtime 0, no name, so the bytes are reproducible), as
// NRRD's gzip encoding needs; else the zlib wrapper (RFC 1950), as MetaImage's CompressedData.
std::string Deflate(const void* data, size_t size, bool gzip) {
  z_stream z{};
  JOINTSYNTH_DEMAND(deflateInit2(&z, 6, Z_DEFLATED, gzip ? 15 + 16 : 15, 8, Z_DEFAULT_STRATEGY) == Z_OK);
  std::string out;
  const auto* in = static_cast<const unsigned char*>(data);
  size_t left = size;
  unsigned char chunk[1 << 16];
  int rc = Z_OK;
  do {
    const size_t take = std::min<size_t>(left, 1u << 30);
    z.next_in = const_cast<Bytef*>(in);
    z.avail_in = static_cast<uInt>(take);
    in += take;
    left -= take;
    const int flush = left == 0 ? Z_FINISH : Z_NO_FLUSH;
    do {
      z.next_out = chunk;
      z.avail_out = sizeof chunk;
      rc = deflate(&z, flush);
      JOINTSYNTH_DEMAND(rc != Z_STREAM_ERROR);
      out.append(reinterpret_cast<const char*>(chunk), sizeof chunk - z.avail_out);
    } while (z.avail_out == 0);
  } while (left > 0);
  JOINTSYNTH_DEMAND(rc == Z_STREAM_END);
  deflateEnd(&z);
  return out;
}

bool IsNrrdPath(const std::string& path) { return EndsWith(Lower(fs::path(path).filename().string()), ".nrrd"); }

bool IsNiftiPath(const std::string& path) {
  const std::string lower = Lower(fs::path(path).filename().string());
  return EndsWith(lower, ".nii") || EndsWith(lower, ".nii.gz") || EndsWith(lower, ".hdr") || EndsWith(lower, ".img");
}

// A whole NRRD file: NrrdHeader, the blank line, the voxels gzip-compressed (float32 or uint16,
// little endian: x86 and ARM Linux are, checked at compile time).
template <class T>
std::string FormatNrrd(const Image<T>& image) {
  static_assert(std::endian::native == std::endian::little);
  const std::string type = std::is_same_v<T, float> ? "float" : "unsigned short";
  std::string file = NrrdHeader(image.geometry, type);
  file.append("\n").append(Deflate(image.data.data(), image.data.size() * sizeof(T), true));
  return file;
}

bool IsMetaImagePath(const std::string& path) { return EndsWith(Lower(fs::path(path).filename().string()), ".mha"); }

// A whole MetaImage (.mha) in the keys and order of ITK's writer, every number as FormatDouble prints
// it: TransformMatrix lists the i, j and k direction columns; AnatomicalOrientation names, as ITK
// does, the side each voxel axis comes from along its largest direction component (the identity in
// LPS is RAI); the voxels zlib-compressed, little endian.
template <class T>
std::string FormatMetaImage(const Image<T>& image) {
  static_assert(std::endian::native == std::endian::little);
  const ImageGeometry& g = image.geometry;
  std::string h = "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n";
  const auto three = [&h](const Eigen::Vector3d& v) {
    h.append(FormatDouble(v.x())).append(" ").append(FormatDouble(v.y())).append(" ").append(FormatDouble(v.z()));
  };
  std::string orientation;
  for (int c = 0; c < 3; ++c) {
    int r = 0;
    g.direction.col(c).cwiseAbs().maxCoeff(&r);
    orientation += (g.direction(r, c) > 0 ? "RAI" : "LPS")[r];
  }
  const std::string data = Deflate(image.data.data(), image.data.size() * sizeof(T), false);
  h.append("CompressedData = True\nCompressedDataSize = ").append(std::to_string(data.size()));
  h.append("\nTransformMatrix = ");
  for (int c = 0; c < 3; ++c) {
    if (c) h.append(" ");
    three(g.direction.col(c));
  }
  h.append("\nOffset = ");
  three(g.origin_mm);
  h.append("\nCenterOfRotation = 0 0 0\nAnatomicalOrientation = ").append(orientation).append("\nElementSpacing = ");
  three(g.spacing_mm);
  h.append("\nDimSize = ").append(std::to_string(g.dims.x())).append(" ").append(std::to_string(g.dims.y()));
  h.append(" ").append(std::to_string(g.dims.z())).append("\nElementType = ");
  h.append(std::is_same_v<T, float> ? "MET_FLOAT" : "MET_USHORT").append("\nElementDataFile = LOCAL\n");
  return h + data;
}

template <class T>
Expected<bool> WriteAtomic(const Image<T>& image, const std::string& path) {
  JOINTSYNTH_DEMAND(static_cast<int64_t>(image.data.size()) == image.geometry.size());
  if (auto err = CheckWritable(image.geometry, path)) return *err;
  // NRRD and MetaImage: written here, so that their numbers are exact and NRRD's header carries the
  // units (WriteFileAtomic checks every write and renames into place).
  if (IsNrrdPath(path)) return WriteFileAtomic(path, FormatNrrd(image));
  if (IsMetaImagePath(path)) return WriteFileAtomic(path, FormatMetaImage(image));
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
  // ITK's NIfTI and MetaImage writers do not report a short write (a full disk, `ulimit -f`): check
  // what reached the disk, as a reader would, before it replaces the destination.
  if (auto bad = CheckWritten(tmp.string())) {
    DiscardTemporary(tmp);
    return FileError(path, "write failed (disk full or file size limit?): the written file is incomplete (" +
                               (bad->field.empty() ? "" : bad->field + ": ") + bad->message + ")");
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
// Reads the NIfTI-1 header's fields at byte offsets, in the file's byte order (`swap`: the other one).
struct NiftiFieldReader {
  const unsigned char* h;
  bool swap;
  int16_t I16(int off) const {
    uint16_t v;
    std::memcpy(&v, h + off, 2);
    if (swap) v = static_cast<uint16_t>((v >> 8) | (v << 8));
    return static_cast<int16_t>(v);
  }
  float F32(int off) const {
    uint32_t v;
    std::memcpy(&v, h + off, 4);
    if (swap) v = __builtin_bswap32(v);
    float x;
    std::memcpy(&x, &v, 4);
    return x;
  }
};

std::optional<uint64_t> NiftiStreamLength(gzFile gz) {
  unsigned char h[352];
  if (gzread(gz, h, sizeof h) != static_cast<int>(sizeof h)) return std::nullopt;
  int32_t sizeof_hdr;
  std::memcpy(&sizeof_hdr, h, 4);
  const bool swap = sizeof_hdr != 348;
  const NiftiFieldReader field{h, swap};
  const auto i16 = [&](int off) { return field.I16(off); };
  const auto f32 = [&](int off) { return field.F32(off); };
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

// Whether `type` is one of MetaIO's element type names (MET_ValueTypeName): the scalar ones, their
// _ARRAY forms and the few others. ITK reports any other as "Unknown component type" without the value.
bool IsMetaElementType(const std::string& type) {
  static const char* kScalars[] = {"MET_ASCII_CHAR", "MET_CHAR", "MET_UCHAR", "MET_SHORT", "MET_USHORT", "MET_INT",
                                   "MET_UINT", "MET_LONG", "MET_ULONG", "MET_LONG_LONG", "MET_ULONG_LONG",
                                   "MET_FLOAT", "MET_DOUBLE", "MET_STRING", "MET_FLOAT_MATRIX", "MET_OTHER", "MET_NONE"};
  std::string base = type;
  if (EndsWith(base, "_ARRAY")) base.resize(base.size() - 6);
  for (const char* name : kScalars)
    if (base == name) return true;
  return false;
}

std::optional<Error> CheckMetaImageComplete(const std::string& path) {
  const std::string lower = Lower(path);
  if (!EndsWith(lower, ".mha") && !EndsWith(lower, ".mhd")) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;  // ITK reports the unreadable file
  bool compressed = false;
  long long compressed_size = -1, header_size = 0, channels = 1, voxels = 1, ndims = 0;
  int element_bytes = 0;
  std::string line;
  for (int lines = 0; lines < 200 && std::getline(in, line); ++lines) {
    const size_t eq = line.find('=');
    if (eq == std::string::npos) return std::nullopt;  // not a MetaImage header: ITK decides
    std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    key.erase(key.find_last_not_of(" \t\r") + 1);
    value.erase(0, value.find_first_not_of(" \t"));
    value.erase(value.find_last_not_of(" \t\r") + 1);
    // Geometry numbers: MetaIO misparses a "nan" (and prints to stderr); name the field instead.
    for (const char* geometry_key : {"ElementSpacing", "ElementSize", "Offset", "Origin", "Position",
                                     "TransformMatrix", "Rotation", "Orientation", "CenterOfRotation"}) {
      if (key != geometry_key) continue;
      std::istringstream numbers(value);
      for (std::string token; numbers >> token;) {
        char* end = nullptr;
        const double x = std::strtod(token.c_str(), &end);
        if (*end != '\0' || !std::isfinite(x))
          return FieldError(path, key, "must be finite numbers, got \"" + value + "\"");
      }
    }
    if (key == "CompressedData") compressed = Lower(value) == "true";
    if (key == "CompressedDataSize") compressed_size = std::atoll(value.c_str());
    if (key == "HeaderSize") header_size = std::atoll(value.c_str());
    if (key == "ElementNumberOfChannels") channels = std::atoll(value.c_str());
    if (key == "ElementType") {
      if (!IsMetaElementType(value))
        return FieldError(path, key, "expected a MetaIO element type (MET_UCHAR, MET_SHORT, MET_USHORT, MET_FLOAT, "
                                     "MET_DOUBLE, ...), got \"" + value.substr(0, 40) + "\"");
      element_bytes = MetaElementBytes(value);
    }
    if (key == "NDims") ndims = std::atoll(value.c_str());
    if (key == "DimSize") {
      std::istringstream dims(value);
      voxels = 1;
      int count = 0;
      for (std::string token; dims >> token; ++count) {
        char* end = nullptr;
        const long long d = std::strtoll(token.c_str(), &end, 10);
        if (*end != '\0' || d < 1)
          return FieldError(path, key, "expected integers >= 1, got \"" + value.substr(0, 60) + "\"");
        voxels *= d;
      }
      if (ndims > 0 && count != ndims)
        return FieldError(path, key, "expected " + std::to_string(ndims) + " sizes (NDims), got " + std::to_string(count));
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
  // Every MetaImage header ends with its ElementDataFile line: an empty file, or one cut before it
  // (a full disk while the writer's header was buffered), is incomplete.
  return FileError(path, "truncated: the header ends before its ElementDataFile line");
}

std::string Num(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// NIfTI-1 single files (.nii, .nii.gz): the header's fields are checked here, so that a bad one is
// named ("dim", "pixdim", "magic", ...) instead of ITK's generic text, and the data's length is
// checked against what the header announces (the NIfTI library fills a short file with zeros).
int NiftiDatatypeBits(int datatype) {
  switch (datatype) {
    case 2: case 256: return 8;            // uint8, int8
    case 4: case 512: return 16;           // int16, uint16
    case 8: case 16: case 768: return 32;  // int32, float32, uint32
    case 64: case 1024: case 1280: return 64;  // float64, int64, uint64
    default: return 0;                     // complex, RGB, ...: ITK decides
  }
}

// The datatype codes of nifti1.h (DT_UINT8 … DT_RGBA32); ITK reports any other as "not recognized as a
// NIFTI file".
bool IsNiftiDatatype(int datatype) {
  for (int code : {2, 4, 8, 16, 32, 64, 128, 256, 512, 768, 1024, 1280, 1536, 1792, 2048, 2304})
    if (datatype == code) return true;
  return false;
}

std::optional<Error> CheckNiftiFile(const std::string& path) {
  const std::string lower = Lower(path);
  const bool gz = EndsWith(lower, ".nii.gz");
  if (!gz && !EndsWith(lower, ".nii")) return std::nullopt;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;  // ITK reports it
  gzFile f = gzopen(path.c_str(), "rb");  // reads plain files too
  if (!f) return std::nullopt;
  unsigned char h[352] = {};
  const int got = gzread(f, h, sizeof h);
  const auto fail = [&](const std::string& field, const std::string& message) {
    gzclose(f);
    return FieldError(path, field, message);
  };
  if (got < 348) return fail("sizeof_hdr", "the NIfTI header is cut short: " + std::to_string(std::max(got, 0)) +
                                               " of 348 bytes");
  int32_t sizeof_hdr;
  std::memcpy(&sizeof_hdr, h, 4);
  const bool swap = sizeof_hdr != 348;
  if (swap && __builtin_bswap32(static_cast<uint32_t>(sizeof_hdr)) != 348) {
    if (sizeof_hdr == 540 || __builtin_bswap32(static_cast<uint32_t>(sizeof_hdr)) == 540)
      return fail("sizeof_hdr", "a NIfTI-2 header (540 bytes); only NIfTI-1 is read");
    return fail("sizeof_hdr", "expected 348 (a NIfTI-1 header), got " + std::to_string(sizeof_hdr));
  }
  const NiftiFieldReader field{h, swap};
  const auto i16 = [&](int off) { return field.I16(off); };
  const auto f32 = [&](int off) { return field.F32(off); };
  if (std::memcmp(h + 344, "n+1", 4) != 0) {
    std::string found;
    for (int i = 344; i < 348 && h[i]; ++i) found += std::isprint(h[i]) ? static_cast<char>(h[i]) : '?';
    return fail("magic", "expected \"n+1\" (a single-file NIfTI-1), got \"" + found + "\"");
  }
  const int ndim = i16(40);
  if (ndim < 1 || ndim > 7) return fail("dim", "dim[0] (the number of dimensions) must be 1 … 7, got " + std::to_string(ndim));
  uint64_t voxels = 1;
  for (int d = 1; d <= ndim; ++d) {
    const int n = i16(40 + 2 * d);
    if (n < 1) return fail("dim", "dim[" + std::to_string(d) + "] must be >= 1, got " + std::to_string(n));
    voxels *= static_cast<uint64_t>(n);
  }
  const int datatype = i16(70), bitpix = i16(72);
  if (!IsNiftiDatatype(datatype))
    return fail("datatype", "expected a NIfTI-1 datatype code (2, 4, 8, 16, 64, 256, 512, 768, 1024, 1280 for "
                            "scalars), got " + std::to_string(datatype));
  const int bits = NiftiDatatypeBits(datatype);
  if (bits != 0 && bitpix != bits)
    return fail("bitpix", "datatype " + std::to_string(datatype) + " has " + std::to_string(bits) +
                              " bits per voxel, the header says " + std::to_string(bitpix));
  if (bitpix <= 0 || bitpix % 8) return fail("bitpix", "expected a positive multiple of 8, got " + std::to_string(bitpix));
  for (int d = 1; d <= std::min(ndim, 3); ++d) {
    const float v = f32(76 + 4 * d);
    if (!std::isfinite(v) || v == 0)
      return fail("pixdim", "pixdim[" + std::to_string(d) + "] (the voxel spacing along " + "xyz"[d - 1] +
                                ") must be a finite non-zero number, got " + Num(v));
  }
  const char* names[] = {"quatern_b", "quatern_c", "quatern_d", "qoffset_x", "qoffset_y", "qoffset_z"};
  for (int i = 0; i < 6; ++i)
    if (!std::isfinite(f32(256 + 4 * i))) return fail(names[i], "must be finite, got " + Num(f32(256 + 4 * i)));
  for (int i = 0; i < 12; ++i)
    if (!std::isfinite(f32(280 + 4 * i)))
      return fail(std::string("srow_") + "xyz"[i / 4], "must be finite, got " + Num(f32(280 + 4 * i)));
  const float vox_offset = f32(108);
  if (!(vox_offset >= 352) || !std::isfinite(vox_offset))
    return fail("vox_offset", "expected >= 352 in a single-file NIfTI, got " + Num(vox_offset));
  const uint64_t expected = static_cast<uint64_t>(vox_offset) + voxels * static_cast<uint64_t>(bitpix / 8);
  uint64_t available = 0;
  if (!gz) {
    available = fs::file_size(path, ec);
  } else {
    // Fast path: the gzip trailer's ISIZE (length mod 2^32) says exactly the expected length.
    unsigned char trailer[4] = {0, 0, 0, 0};
    if (std::FILE* raw = std::fopen(path.c_str(), "rb")) {
      if (std::fseek(raw, -4, SEEK_END) == 0 && std::fread(trailer, 1, 4, raw) != 4) std::memset(trailer, 0, 4);
      std::fclose(raw);
    }
    const uint32_t isize = trailer[0] | (trailer[1] << 8) | (trailer[2] << 16) | (static_cast<uint32_t>(trailer[3]) << 24);
    if (isize == static_cast<uint32_t>(expected)) {
      gzclose(f);
      return std::nullopt;
    }
    available = static_cast<uint64_t>(got);
    std::vector<char> buffer(1 << 20);
    for (int n; (n = gzread(f, buffer.data(), static_cast<unsigned>(buffer.size()))) > 0;) available += n;
  }
  gzclose(f);
  if (available < expected)
    return FieldError(path, "dim", "the data is cut short: the header announces " + std::to_string(expected) +
                                       " bytes (offset and voxels), the file holds " + std::to_string(available));
  return std::nullopt;
}

// The NIfTI library silently replaces a NaN or infinite float voxel by 0 on reading (so a volume
// of ±inf read back as zeros). Scan the raw float data of a NIfTI file for them first; `path` has
// passed CheckNiftiFile. Only float32/float64 files are scanned (integers are always finite).
std::optional<Error> CheckNiftiFloatsFinite(const std::string& path) {
  const std::string lower = Lower(path);
  if (!EndsWith(lower, ".nii") && !EndsWith(lower, ".nii.gz")) return std::nullopt;
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) return std::nullopt;
  unsigned char h[352] = {};
  if (gzread(f, h, sizeof h) < 348) {
    gzclose(f);
    return std::nullopt;
  }
  int32_t sizeof_hdr;
  std::memcpy(&sizeof_hdr, h, 4);
  const bool swap = sizeof_hdr != 348;
  const auto i16 = [&](int off) {
    uint16_t v;
    std::memcpy(&v, h + off, 2);
    if (swap) v = static_cast<uint16_t>((v >> 8) | (v << 8));
    return static_cast<int16_t>(v);
  };
  const int datatype = i16(70);
  const int bytes = datatype == 16 ? 4 : datatype == 64 ? 8 : 0;
  float vox_offset_f;
  {
    uint32_t v;
    std::memcpy(&v, h + 108, 4);
    if (swap) v = __builtin_bswap32(v);
    std::memcpy(&vox_offset_f, &v, 4);
  }
  if (bytes == 0 || gzseek(f, static_cast<z_off_t>(vox_offset_f), SEEK_SET) < 0) {
    gzclose(f);
    return std::nullopt;
  }
  const int64_t nx = std::max<int16_t>(i16(42), 1), ny = std::max<int16_t>(i16(44), 1);
  std::vector<unsigned char> buffer(1 << 20);
  int64_t index = 0;
  for (int n; (n = gzread(f, buffer.data(), static_cast<unsigned>(buffer.size()))) > 0;) {
    for (int at = 0; at + bytes <= n; at += bytes, ++index) {
      // The exponent bits all set: an infinity or a NaN. The exponent is in the value's top bytes.
      const unsigned char* b = buffer.data() + at;
      const unsigned hi = swap ? b[0] : b[bytes - 1], next = swap ? b[1] : b[bytes - 2];
      const bool all_ones = bytes == 4 ? ((hi & 0x7f) == 0x7f && (next & 0x80) == 0x80)
                                       : ((hi & 0x7f) == 0x7f && (next & 0xf0) == 0xf0);
      if (!all_ones) continue;
      double value = 0;
      unsigned char copy[8];
      for (int c = 0; c < bytes; ++c) copy[c] = swap ? b[bytes - 1 - c] : b[c];
      if (bytes == 4) {
        float x;
        std::memcpy(&x, copy, 4);
        value = x;
      } else {
        std::memcpy(&value, copy, 8);
      }
      gzclose(f);
      std::ostringstream msg;
      msg << "voxel (" << index % nx << ", " << (index / nx) % ny << ", " << index / (nx * ny) << ") holds "
          << value << "; expected finite values";
      return FileError(path, msg.str());
    }
    if (n % bytes) break;  // a partial value at a chunk's end cannot happen with 1 MiB chunks
  }
  gzclose(f);
  return std::nullopt;
}

// NRRD (.nrrd, .nhdr, .seg.nrrd): the header's fields, named, before teem's terse messages.
std::optional<Error> CheckNrrdHeader(const std::string& path) {
  const std::string lower = Lower(path);
  if (!EndsWith(lower, ".nrrd") && !EndsWith(lower, ".nhdr")) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::string line;
  if (!std::getline(in, line) || line.rfind("NRRD000", 0) != 0)
    return FieldError(path, "magic", "expected a first line NRRD0001 … NRRD0005");
  int dimension = -1;
  std::string sizes, type, encoding, data_file;
  bool sizes_given = false;
  for (int lines = 0; lines < 10000 && std::getline(in, line); ++lines) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) break;
    if (line[0] == '#') continue;
    const size_t colon = line.find(": ");
    if (colon == std::string::npos) continue;  // key:=value pairs and the like: teem decides
    const std::string key = line.substr(0, colon), value = line.substr(colon + 2);
    if (key == "dimension") {
      char* end = nullptr;
      const long d = std::strtol(value.c_str(), &end, 10);
      if (value.empty() || *end != '\0' || d < 1 || d > 16)
        return FieldError(path, "dimension", "expected an integer 1 … 16, got \"" + value + "\"");
      dimension = static_cast<int>(d);
    } else if (key == "sizes") {
      sizes = value;
      sizes_given = true;
    } else if (key == "type") {
      type = value;
    } else if (key == "encoding") {
      encoding = value;
    } else if (key == "space origin" || key == "space directions" || key == "spacings") {
      const std::string lv = Lower(value);
      if (lv.find("inf") != std::string::npos || (key == "space origin" && lv.find("nan") != std::string::npos) ||
          (key == "space directions" && lv.find("nan") != std::string::npos))
        return FieldError(path, key, "must be finite, got \"" + value + "\"");
    }
  }
  if (dimension < 0) return FieldError(path, "dimension", "missing");
  if (!sizes_given) return FieldError(path, "sizes", "missing");
  std::istringstream sz(sizes);
  int count = 0;
  for (std::string token; sz >> token; ++count) {
    char* end = nullptr;
    const long long n = std::strtoll(token.c_str(), &end, 10);
    if (*end != '\0' || n < 1)
      return FieldError(path, "sizes", "expected " + std::to_string(dimension) + " integers >= 1, got \"" + sizes + "\"");
  }
  if (count != dimension)
    return FieldError(path, "sizes", "expected " + std::to_string(dimension) + " sizes (the dimension), got " +
                                         std::to_string(count));
  if (type.empty()) return FieldError(path, "type", "missing");
  if (encoding.empty()) return FieldError(path, "encoding", "missing");
  static const char* kEncodings[] = {"raw", "gzip", "gz", "bzip2", "bz2", "ascii", "text", "txt", "hex"};
  bool known = false;
  for (const char* e : kEncodings) known |= Lower(encoding) == e;
  if (!known) return FieldError(path, "encoding", "expected raw, gzip, bzip2, ascii or hex, got \"" + encoding + "\"");
  return std::nullopt;
}

std::optional<Error> CheckBeforeItk(const std::string& path) {
  if (auto err = CheckGzipIntact(path)) return err;
  if (auto err = CheckNiftiFile(path)) return err;
  if (auto err = CheckNiftiFloatsFinite(path)) return err;
  if (auto err = CheckNrrdHeader(path)) return err;
  return CheckMetaImageComplete(path);
}

// What a writer left on disk is whole: the same checks as before reading, except the scan of the
// values (the image's own values were written).
std::optional<Error> CheckWritten(const std::string& path) {
  if (auto err = CheckGzipIntact(path)) return err;
  if (auto err = CheckNiftiFile(path)) return err;
  if (auto err = CheckNrrdHeader(path)) return err;
  return CheckMetaImageComplete(path);
}

ImageGeometry FromNiftiFloats(ImageGeometry g) {
  for (int a = 0; a < 3; ++a) {
    g.origin_mm[a] = FromFloatField(g.origin_mm[a]);
    g.spacing_mm[a] = FromFloatField(g.spacing_mm[a]);
  }
  return g;
}

// Spacing, origin and direction as read: a NaN or an infinity would reach VNL and abort there.
std::optional<Error> CheckGeometry(const std::string& path, const ImageGeometry& g) {
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(g.spacing_mm[a]) || !(g.spacing_mm[a] > 0))
      return FieldError(path, "spacing", std::string("the voxel spacing along ") + "xyz"[a] +
                                             " must be a finite number > 0, got " + Num(g.spacing_mm[a]));
  if (!g.origin_mm.allFinite())
    return FieldError(path, "origin", "must be finite, got (" + Num(g.origin_mm.x()) + ", " + Num(g.origin_mm.y()) +
                                          ", " + Num(g.origin_mm.z()) + ")");
  if (!g.direction.allFinite() || !(std::abs(g.direction.determinant()) > 1e-6))
    return FieldError(path, "direction", "the direction cosines must be finite and independent");
  return std::nullopt;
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
  if (IsNiftiPath(path)) out.geometry = FromNiftiFloats(out.geometry);
  if (auto err = CheckGeometry(path, out.geometry)) return *err;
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
  if (IsNiftiPath(path)) out.geometry = FromNiftiFloats(out.geometry);
  if (auto err = CheckGeometry(path, out.geometry)) return *err;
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

// Appends only: GCC 12's -Wrestrict misfires on `"literal" + std::string` at -O3.
std::string NrrdHeader(const ImageGeometry& g, const std::string& type) {
  std::string h = "NRRD0004\n# Complete NRRD file format specification at:\n# http://teem.sourceforge.net/nrrd/format.html\n";
  const auto vector = [&h](const Eigen::Vector3d& v) {
    h.append("(").append(FormatDouble(v.x())).append(",").append(FormatDouble(v.y())).append(",");
    h.append(FormatDouble(v.z())).append(")");
  };
  h.append("type: ").append(type).append("\ndimension: 3\nspace: left-posterior-superior\nsizes: ");
  h.append(std::to_string(g.dims.x())).append(" ").append(std::to_string(g.dims.y())).append(" ");
  h.append(std::to_string(g.dims.z())).append("\nspace directions:");
  for (int a = 0; a < 3; ++a) {
    h.append(" ");
    vector(g.direction.col(a) * g.spacing_mm[a]);
  }
  h.append("\nkinds: domain domain domain\nendian: little\nencoding: gzip\n");
  h.append("space units: \"mm\" \"mm\" \"mm\"\nspace origin: ");
  vector(g.origin_mm);
  h.append("\n");
  return h;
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
  if (Expected<bool> made = MakeOutputFolder(folder); !made.ok()) return made.error();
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
