// Tests voxel/imaging/volume_io.h against hostile files: NaN/inf spacing, origin or direction
// are refused on read (they aborted inside VNL); a NIfTI shorter than its header says, or with a
// corrupt magic, is refused (it read as zeros / was accepted); header errors name the bad field.
#include <unistd.h>

#include <cmath>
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

}  // namespace
}  // namespace jointsynth
