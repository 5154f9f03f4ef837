// Tests voxel/imaging/volume_io.h against hostile files: NaN/inf spacing, origin or direction
// are refused on read (they aborted inside VNL); a NIfTI shorter than its header says, or with a
// corrupt magic, is refused (it read as zeros / was accepted); header errors name the bad field.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "voxel/imaging/volume_io.h"

namespace jointsynth {
namespace {

namespace fs = std::filesystem;

class VolumeIoHostile : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("jointsynth_volume_hostile_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  // A small float volume written as an uncompressed NIfTI; returns its bytes.
  std::vector<char> GoodNifti() {
    ScalarImage img;
    img.geometry.dims = {4, 3, 2};
    img.geometry.spacing_mm = {0.5, 0.75, 2.0};
    img.data.resize(24);
    for (int v = 0; v < 24; ++v) img.data[v] = static_cast<float>(v);
    EXPECT_TRUE(WriteScalarImage(img, Path("good.nii")).ok());
    std::ifstream in(Path("good.nii"), std::ios::binary);
    return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  std::string Write(const std::string& name, const std::vector<char>& bytes) {
    std::ofstream out(Path(name), std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return Path(name);
  }
  fs::path dir_;
};

template <class T>
void Poke(std::vector<char>& bytes, size_t offset, T value) {
  std::memcpy(bytes.data() + offset, &value, sizeof value);
}

TEST_F(VolumeIoHostile, GoodFileReads) {
  const std::vector<char> good = GoodNifti();
  ASSERT_EQ(good.size(), 352u + 24 * 4) << "a float32 NIfTI-1: 352 header bytes, then the voxels";
  auto img = ReadScalarImage(Write("copy.nii", good));
  ASSERT_TRUE(img.ok()) << img.error().ToString();
  EXPECT_EQ(img->data[23], 23.f);
}

TEST_F(VolumeIoHostile, NonFiniteSpacingIsRefusedNamingTheField) {
  std::vector<char> bytes = GoodNifti();
  Poke<float>(bytes, 80, NAN);  // pixdim[1]
  const std::string nan_path = Write("nan.nii", bytes);
  EXPECT_EQ(ReadScalarImage(nan_path).error().ToString(),
            nan_path + ": pixdim: pixdim[1] (the voxel spacing along x) must be a finite non-zero number, got nan");
  EXPECT_EQ(ReadLabelImage(nan_path).error().field, "pixdim");
  bytes = GoodNifti();
  Poke<float>(bytes, 88, INFINITY);  // pixdim[3]
  EXPECT_EQ(ReadScalarImage(Write("inf.nii", bytes)).error().field, "pixdim");
  bytes = GoodNifti();
  Poke<float>(bytes, 268, NAN);  // qoffset_x
  EXPECT_EQ(ReadScalarImage(Write("origin.nii", bytes)).error().field, "qoffset_x");
  bytes = GoodNifti();
  Poke<float>(bytes, 284, INFINITY);  // srow_x[1]
  EXPECT_EQ(ReadScalarImage(Write("srow.nii", bytes)).error().field, "srow_x");
}

TEST_F(VolumeIoHostile, NonFiniteGeometryInMetaImageHeadersIsRefusedNamingTheField) {
  // A MetaImage with a NaN spacing and one with an infinite origin (MetaIO itself misparses them).
  const std::vector<char> raw(24 * 4, 0);
  Write("v.raw", raw);
  for (const auto& [name, line, field] :
       {std::tuple{"s.mhd", "ElementSpacing = nan 1 1\nOffset = 0 0 0\n", "ElementSpacing"},
        std::tuple{"o.mhd", "ElementSpacing = 1 1 1\nOffset = 0 inf 0\n", "Offset"}}) {
    std::ofstream h(Path(name));
    h << "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n" << line
      << "DimSize = 4 3 2\nElementType = MET_FLOAT\nElementDataFile = v.raw\n";
    h.close();
    Expected<ScalarImage> img = ReadScalarImage(Path(name));
    ASSERT_FALSE(img.ok()) << name;
    EXPECT_EQ(img.error().field, field) << img.error().ToString();
  }
}

TEST_F(VolumeIoHostile, ShortDataAndCorruptMagicAreRefused) {
  std::vector<char> bytes = GoodNifti();
  bytes.resize(bytes.size() - 10);
  const std::string short_path = Write("short.nii", bytes);
  EXPECT_EQ(ReadScalarImage(short_path).error().ToString(),
            short_path + ": dim: the data is cut short: the header announces 448 bytes (offset and voxels), the "
                         "file holds 438");
  bytes = GoodNifti();
  std::memcpy(bytes.data() + 344, "xyz", 4);
  const std::string magic_path = Write("magic.nii", bytes);
  EXPECT_EQ(ReadScalarImage(magic_path).error().ToString(),
            magic_path + ": magic: expected \"n+1\" (a single-file NIfTI-1), got \"xyz\"");
  bytes = GoodNifti();
  Poke<int16_t>(bytes, 42, -5);  // dim[1]
  EXPECT_EQ(ReadScalarImage(Write("dim.nii", bytes)).error().message, "dim[1] must be >= 1, got -5");
  bytes = GoodNifti();
  Poke<int16_t>(bytes, 72, 12);  // bitpix for float32
  EXPECT_EQ(ReadScalarImage(Write("bitpix.nii", bytes)).error().field, "bitpix");
  bytes.resize(100);
  EXPECT_EQ(ReadScalarImage(Write("header.nii", bytes)).error().message,
            "the NIfTI header is cut short: 100 of 348 bytes");
}

TEST_F(VolumeIoHostile, NrrdHeaderErrorsNameTheField) {
  const auto nrrd = [&](const std::string& name, const std::string& header) {
    std::ofstream out(Path(name), std::ios::binary);
    out << header << "\n" << std::string(24 * 4, '\0');
    out.close();
    return ReadScalarImage(Path(name));
  };
  const std::string base = "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 3 2\nencoding: raw\nendian: little\n";
  ASSERT_TRUE(nrrd("ok.nrrd", base).ok());
  EXPECT_EQ(nrrd("sizes.nrrd", "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 3\nencoding: raw\n").error().ToString(),
            Path("sizes.nrrd") + ": sizes: expected 3 sizes (the dimension), got 2");
  EXPECT_EQ(nrrd("dim.nrrd", "NRRD0004\ntype: float\ndimension: x\nsizes: 4 3 2\nencoding: raw\n").error().field,
            "dimension");
  EXPECT_EQ(nrrd("enc.nrrd", "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 3 2\nencoding: zip\n").error().field,
            "encoding");
  EXPECT_EQ(nrrd("org.nrrd", base + "space: left-posterior-superior\nspace origin: (0,nan,0)\n").error().field,
            "space origin");
  EXPECT_EQ(nrrd("magic.nrrd", "NRRX0004\ntype: float\n").error().field, "magic");
}

// Errors that ITK and teem raise, as the reader reports them: the reason, never ITK's object address
// ("NrrdImageIO(0x55d0...)") or a bare "Error reading FILE:" with the reason left on teem's later lines.
TEST_F(VolumeIoHostile, ItkAndTeemErrorsSayWhatIsWrong) {
  const auto read = [&](const std::string& name, const std::string& text) {
    std::ofstream out(Path(name), std::ios::binary);
    out << text;
    out.close();
    const Expected<ScalarImage> img = ReadScalarImage(Path(name));
    EXPECT_FALSE(img.ok()) << name;
    if (img.ok()) return std::string();
    const std::string message = img.error().ToString();
    EXPECT_EQ(message.find("0x"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_NE(message.back(), ':') << message;
    return message;
  };
  const std::string head = "NRRD0004\ndimension: 3\nsizes: 2 2 2\n";
  const std::string voxels(16, '\0');
  EXPECT_NE(read("type.nrrd", head + "type: banana\nencoding: raw\n\n" + voxels).find("banana"), std::string::npos);
  EXPECT_NE(read("endian.nrrd", head + "type: short\nencoding: raw\n\n" + voxels).find("endian"), std::string::npos);
  EXPECT_NE(read("kinds.nrrd", head + "type: uchar\nkinds: domain domain banana\nencoding: raw\n\n" + voxels).find("banana"),
            std::string::npos);
  EXPECT_NE(read("detached.nhdr", head + "type: uchar\nencoding: raw\ndata file: nowhere.raw\n").find("nowhere.raw"),
            std::string::npos);
  read("short.nrrd", "NRRD0004\ndimension: 3\nsizes: 20 20 20\ntype: uchar\nencoding: raw\n\n" + voxels);
  EXPECT_NE(read("gzip.nrrd", head + "type: uchar\nencoding: gzip\n\nzzzz").find("expected 8 bytes"), std::string::npos);
  // NIfTI: a datatype code that nifti1.h does not define is named (ITK: "not recognized as a NIFTI file").
  std::vector<char> bytes = GoodNifti();
  Poke<int16_t>(bytes, 70, 999);
  EXPECT_EQ(ReadScalarImage(Write("datatype.nii", bytes)).error().field, "datatype");
  Poke<int16_t>(bytes, 70, 0);
  EXPECT_EQ(ReadScalarImage(Write("datatype0.nii", bytes)).error().field, "datatype");
  // MetaImage: an unknown ElementType and a DimSize that disagrees with NDims, named.
  const std::string mha = "ObjectType = Image\nNDims = 3\n";
  EXPECT_EQ(read("type.mha", mha + "DimSize = 2 2 2\nElementType = MET_BANANA\nElementDataFile = LOCAL\n" + voxels),
            Path("type.mha") + ": ElementType: expected a MetaIO element type (MET_UCHAR, MET_SHORT, MET_USHORT, "
                               "MET_FLOAT, MET_DOUBLE, ...), got \"MET_BANANA\"");
  EXPECT_EQ(read("dims.mha", mha + "DimSize = 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n" + voxels),
            Path("dims.mha") + ": DimSize: expected 3 sizes (NDims), got 2");
  EXPECT_EQ(read("dims0.mha", mha + "DimSize = 2 0 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n" + voxels),
            Path("dims0.mha") + ": DimSize: expected integers >= 1, got \"2 0 2\"");
  // The other MetaIO types still read (an array type, a long).
  std::ofstream(Path("long.mha"), std::ios::binary) << mha << "DimSize = 2 2 2\nElementType = MET_INT\nElementDataFile = LOCAL\n"
                                                    << std::string(32, '\0');
  EXPECT_TRUE(ReadScalarImage(Path("long.mha")).ok());
}

// A file name with a doubled extension ("scan.nii.nii") is written and read back like any other.
TEST_F(VolumeIoHostile, DoubledExtensionWritesAndReadsBack) {
  ScalarImage img;
  img.geometry.dims = {4, 3, 2};
  img.geometry.spacing_mm = {0.5, 0.75, 2.0};
  img.data.assign(24, 3.f);
  const Expected<bool> written = WriteScalarImage(img, Path("scan.nii.nii"));
  ASSERT_TRUE(written.ok()) << written.error().ToString();
  const Expected<ScalarImage> back = ReadScalarImage(Path("scan.nii.nii"));
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(back->data, img.data);
}

}  // namespace
}  // namespace jointsynth
