// Tests voxel/imaging/volume_io.h: round trips, the LPS convention against hand-written headers (so that
// the expected geometry does not come from ITK), DICOM slice order, and one-line errors.
#include "voxel/imaging/volume_io.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <zlib.h>

namespace jointsynth {
namespace {

namespace fs = std::filesystem;

class VolumeIo : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("jointsynth_volume_io_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  // Files in the test folder, to check that no temporary file is left behind.
  std::vector<std::string> Listing() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path dir_;
};

Eigen::Matrix3d Rotation(double rx, double ry, double rz) {
  return (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

ImageGeometry ObliqueGeometry() {
  ImageGeometry g;
  g.dims = {7, 5, 4};
  g.spacing_mm = {0.625, 0.75, 1.05};
  g.origin_mm = {-12.5, 33.25, 7.0};
  g.direction = Rotation(0.3, -0.2, 0.5);
  return g;
}

ScalarImage RandomScalar(const ImageGeometry& g, unsigned seed) {
  ScalarImage img;
  img.geometry = g;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1000.f, 3000.f);
  img.data.resize(g.size());
  for (float& v : img.data) v = u(rng);
  return img;
}

LabelImage RandomLabels(const ImageGeometry& g, unsigned seed) {
  LabelImage img;
  img.geometry = g;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, 65535);
  img.data.resize(g.size());
  for (uint16_t& v : img.data) v = static_cast<uint16_t>(u(rng));
  return img;
}

// NIfTI-1 stores spacing, origin and the sform in float32 (and the rotation as a float32
// quaternion), so geometry survives to ~1e-7 relative; 1e-5 mm / 1e-6 covers that with margin.
// NRRD and MetaImage are text with enough digits for the same tolerance.
void ExpectSameGeometry(const ImageGeometry& a, const ImageGeometry& b) {
  EXPECT_EQ(a.dims, b.dims);
  EXPECT_LT((a.spacing_mm - b.spacing_mm).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((a.origin_mm - b.origin_mm).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((a.direction - b.direction).cwiseAbs().maxCoeff(), 1e-6) << a.direction << "\nvs\n"
                                                                     << b.direction;
}

void ExpectOneLineNaming(const Error& e, const std::string& path) {
  const std::string s = e.ToString();
  EXPECT_NE(s.find(path), std::string::npos) << s;
  EXPECT_EQ(s.find('\n'), std::string::npos) << s;
}

TEST_F(VolumeIo, ScalarRoundTripsKeepValuesAndGeometry) {
  for (const char* name : {"a.nii", "a.nii.gz", "a.nrrd", "a.mha"}) {
    SCOPED_TRACE(name);
    const ScalarImage img = RandomScalar(ObliqueGeometry(), 7);
    ASSERT_TRUE(WriteScalarImage(img, Path(name)).ok());
    auto back = ReadScalarImage(Path(name));
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    ExpectSameGeometry(back->geometry, img.geometry);
    EXPECT_EQ(back->data, img.data);  // float32 in, float32 out: bit-identical
  }
  EXPECT_EQ(Listing(), (std::vector<std::string>{"a.mha", "a.nii", "a.nii.gz", "a.nrrd"}));
}

TEST_F(VolumeIo, LabelRoundTripsKeepEveryUint16) {
  for (const char* name : {"l.nii.gz", "l.seg.nrrd", "l.mha"}) {
    SCOPED_TRACE(name);
    ImageGeometry g = ObliqueGeometry();
    g.direction.col(0) *= -1;  // left-handed (det −1), as many NIfTI files are in LPS
    const LabelImage img = RandomLabels(g, 11);
    ASSERT_TRUE(WriteLabelImage(img, Path(name)).ok());
    auto back = ReadLabelImage(Path(name));
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    ExpectSameGeometry(back->geometry, img.geometry);
    EXPECT_EQ(back->data, img.data);
  }
}

// ---- Hand-written files: the expected geometry comes from the format specifications. ----

void Put(std::vector<char>& buf, size_t offset, const void* src, size_t n) {
  std::memcpy(buf.data() + offset, src, n);
}
template <class T>
void PutValue(std::vector<char>& buf, size_t offset, T v) {
  Put(buf, offset, &v, sizeof v);
}

// A NIfTI-1 single file (.nii) with int16 data v(i, j, k) = i + 10 j + 100 k, written byte by
// byte from the NIfTI-1 header layout (nifti1.h: dim @40, datatype @70, bitpix @72, pixdim @76,
// vox_offset @108, qform_code @252, sform_code @254, quatern_b/c/d @256, qoffset @268, srow_x/y/z
// @280/296/312, magic "n+1" @344). Its sform and qform both map ijk to RAS mm:
//   R_ras = rotation by +90° about z (i → +A, j → −R, k → +S), spacing (0.5, 0.75, 2), offset
//   (10, −20, 30) mm RAS. The quaternion of that rotation is (cos 45°, 0, 0, sin 45°).
std::vector<char> HandWrittenNifti(const int dims[3], int sform_code, int qform_code) {
  const int n = dims[0] * dims[1] * dims[2];
  std::vector<char> buf(352 + 2 * n, 0);
  PutValue<int32_t>(buf, 0, 348);
  const int16_t dim[8] = {3, static_cast<int16_t>(dims[0]), static_cast<int16_t>(dims[1]),
                          static_cast<int16_t>(dims[2]), 1, 1, 1, 1};
  Put(buf, 40, dim, sizeof dim);
  PutValue<int16_t>(buf, 70, 4);   // NIFTI_TYPE_INT16
  PutValue<int16_t>(buf, 72, 16);  // bitpix
  const float pixdim[8] = {1.f, 0.5f, 0.75f, 2.f, 1.f, 1.f, 1.f, 1.f};  // pixdim[0] = qfac = 1
  Put(buf, 76, pixdim, sizeof pixdim);
  PutValue<float>(buf, 108, 352.f);
  PutValue<float>(buf, 112, 1.f);  // scl_slope
  buf[123] = 2;                    // xyzt_units: mm
  PutValue<int16_t>(buf, 252, static_cast<int16_t>(qform_code));
  PutValue<int16_t>(buf, 254, static_cast<int16_t>(sform_code));
  const float s = static_cast<float>(std::sqrt(0.5));
  const float quat[6] = {0.f, 0.f, s, 10.f, -20.f, 30.f};  // b, c, d, qoffset x, y, z
  Put(buf, 256, quat, sizeof quat);
  // srow = R_ras · diag(spacing) | offset: column i = (0, 1, 0)·0.5, j = (−1, 0, 0)·0.75, k = z·2.
  const float srow[12] = {0.f, -0.75f, 0.f, 10.f, 0.5f, 0.f, 0.f, -20.f, 0.f, 0.f, 2.f, 30.f};
  Put(buf, 280, srow, sizeof srow);
  std::memcpy(buf.data() + 344, "n+1\0", 4);
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) {
        const int v = i + dims[0] * (j + dims[1] * k);
        PutValue<int16_t>(buf, 352 + 2 * v, static_cast<int16_t>(i + 10 * j + 100 * k));
      }
  return buf;
}

void WriteBytes(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// LPS = diag(−1, −1, 1) · RAS (DICOM's patient frame against NIfTI's): negate x and y.
void ExpectHandWrittenGeometryInLps(const ImageGeometry& g) {
  EXPECT_EQ(g.dims, Eigen::Vector3i(4, 3, 2));
  EXPECT_LT((g.spacing_mm - Eigen::Vector3d(0.5, 0.75, 2.0)).norm(), 1e-6);
  EXPECT_LT((g.origin_mm - Eigen::Vector3d(-10, 20, 30)).norm(), 1e-5);
  Eigen::Matrix3d expected;
  expected.col(0) = Eigen::Vector3d(0, -1, 0);  // i: +A in RAS = −P… = (0, −1, 0) in LPS
  expected.col(1) = Eigen::Vector3d(1, 0, 0);   // j: −R in RAS = +L = (1, 0, 0) in LPS
  expected.col(2) = Eigen::Vector3d(0, 0, 1);
  EXPECT_LT((g.direction - expected).cwiseAbs().maxCoeff(), 1e-6) << g.direction;
}

TEST_F(VolumeIo, NiftiRasHeaderReadsBackInLps) {
  const int dims[3] = {4, 3, 2};
  for (int codes = 0; codes < 3; ++codes) {
    // Both forms, then sform only, then qform only: each alone must give the same LPS geometry.
    const int sform = codes == 2 ? 0 : 1, qform = codes == 1 ? 0 : 1;
    SCOPED_TRACE("sform_code " + std::to_string(sform) + " qform_code " + std::to_string(qform));
    WriteBytes(Path("hand.nii"), HandWrittenNifti(dims, sform, qform));
    auto img = ReadScalarImage(Path("hand.nii"));
    ASSERT_TRUE(img.ok()) << img.error().ToString();
    ExpectHandWrittenGeometryInLps(img->geometry);
    EXPECT_EQ(img->at(3, 2, 1), 3 + 20 + 100);
    EXPECT_EQ(img->at(1, 0, 0), 1);
    // World position of voxel (1, 2, 1): RAS = (10 − 2·0.75, −20 + 1·0.5, 30 + 2) → LPS (−8.5, 19.5, 32).
    EXPECT_LT((img->geometry.IndexToWorld_mm({1, 2, 1}) - Eigen::Vector3d(-8.5, 19.5, 32)).norm(),
              1e-5);
  }
}

TEST_F(VolumeIo, NiftiWrittenStoresRasInTheSform) {
  // Write our LPS geometry, then read the sform bytes of the file directly.
  ScalarImage img;
  img.geometry.dims = {4, 3, 2};
  img.geometry.spacing_mm = {0.5, 0.75, 2.0};
  img.geometry.origin_mm = {-10, 20, 30};
  img.geometry.direction << 0, 1, 0, -1, 0, 0, 0, 0, 1;  // columns (0,−1,0), (1,0,0), (0,0,1)
  img.data.assign(img.geometry.size(), 0.f);
  ASSERT_TRUE(WriteScalarImage(img, Path("w.nii")).ok());
  std::ifstream in(Path("w.nii"), std::ios::binary);
  std::vector<char> head(348);
  in.read(head.data(), 348);
  int16_t sform_code = 0;
  float srow[12];
  std::memcpy(&sform_code, head.data() + 254, 2);
  std::memcpy(srow, head.data() + 280, sizeof srow);
  EXPECT_GT(sform_code, 0);
  const float expected[12] = {0.f, -0.75f, 0.f, 10.f, 0.5f, 0.f, 0.f, -20.f, 0.f, 0.f, 2.f, 30.f};
  for (int e = 0; e < 12; ++e) EXPECT_NEAR(srow[e], expected[e], 1e-5) << "srow element " << e;
}

TEST_F(VolumeIo, HandWrittenNrrdInRasAndMetaImageInLps) {
  // The same image as HandWrittenNifti, described by a detached NRRD header in RAS and by a
  // MetaImage header in LPS (MetaImage is always LPS; TransformMatrix lists the i, j, k axes).
  std::vector<char> raw(2 * 24);
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i)
        PutValue<int16_t>(raw, 2 * (i + 4 * (j + 3 * k)), static_cast<int16_t>(i + 10 * j + 100 * k));
  WriteBytes(Path("data.raw"), raw);
  {
    std::ofstream h(Path("hand.nhdr"));
    h << "NRRD0004\ntype: short\ndimension: 3\nspace: right-anterior-superior\nsizes: 4 3 2\n"
         "space directions: (0,0.5,0) (-0.75,0,0) (0,0,2)\nkinds: domain domain domain\n"
         "endian: little\nencoding: raw\nspace origin: (10,-20,30)\ndata file: data.raw\n";
  }
  {
    std::ofstream h(Path("hand.mhd"));
    h << "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
         "TransformMatrix = 0 -1 0 1 0 0 0 0 1\nOffset = -10 20 30\nElementSpacing = 0.5 0.75 2\n"
         "DimSize = 4 3 2\nElementType = MET_SHORT\nElementDataFile = data.raw\n";
  }
  for (const char* name : {"hand.nhdr", "hand.mhd"}) {
    SCOPED_TRACE(name);
    auto img = ReadScalarImage(Path(name));
    ASSERT_TRUE(img.ok()) << img.error().ToString();
    ExpectHandWrittenGeometryInLps(img->geometry);
    EXPECT_EQ(img->at(3, 2, 1), 123);
    auto labels = ReadLabelImage(Path(name));
    ASSERT_TRUE(labels.ok()) << labels.error().ToString();
    EXPECT_EQ(labels->at(2, 1, 1), 112);
  }
}

// ---- Written headers: exact numbers, units and the ITK/Slicer conventions. ----

// The phantom's geometry (0.625 x 0.625 x 1.05 mm, origin z = -24.675): teem printed that origin as
// -24.675000000000001, and NIfTI's float32 read back as -24.674999237060547.
ImageGeometry PhantomLikeGeometry() {
  ImageGeometry g;
  g.dims = {10, 4, 2};  // VTK 9.1's vtkNrrdReader takes a first axis of up to 9 entries for components
  g.spacing_mm = {0.625, 0.625, 1.05};
  g.origin_mm = {-39.6875, -39.6875, -24.675};
  g.direction << -1, 0, 0, 0, 1, 0, 0, 0, -1;  // flipped i and k axes: directions of 0 and ±1
  return g;
}

std::string Header(const std::string& nrrd) { return nrrd.substr(0, nrrd.find("\n\n") + 1); }

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The NIfTI-1 header of a .nii or .nii.gz (gzread reads both).
std::vector<char> NiftiHeader(const std::string& path) {
  std::vector<char> h(348, 0);
  gzFile f = gzopen(path.c_str(), "rb");
  EXPECT_NE(f, nullptr) << path;
  if (f) {
    EXPECT_EQ(gzread(f, h.data(), 348), 348) << path;
    gzclose(f);
  }
  return h;
}

TEST_F(VolumeIo, NrrdHeaderIsExactWithUnitsInSlicersConvention) {
  const ScalarImage img = RandomScalar(PhantomLikeGeometry(), 5);
  ASSERT_TRUE(WriteScalarImage(img, Path("v.nrrd")).ok());
  const std::string header = Header(Slurp(Path("v.nrrd")));
  // The lines as the NRRD specification and 3D Slicer write them, the numbers as typed above.
  for (const char* line : {"NRRD0004\n", "\ntype: float\n", "\ndimension: 3\n", "\nspace: left-posterior-superior\n",
                           "\nsizes: 10 4 2\n", "\nspace directions: (-0.625,0,0) (0,0.625,0) (0,0,-1.05)\n",
                           "\nkinds: domain domain domain\n", "\nendian: little\n", "\nencoding: gzip\n",
                           "\nspace units: \"mm\" \"mm\" \"mm\"\n", "\nspace origin: (-39.6875,-39.6875,-24.675)\n"})
    EXPECT_NE(header.find(line), std::string::npos) << "no line " << line << " in\n" << header;
  EXPECT_EQ(header.find("00000"), std::string::npos) << header;
  // Read back to the bit: origin, spacing and direction, and every voxel.
  auto back = ReadScalarImage(Path("v.nrrd"));
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(back->geometry.dims, img.geometry.dims);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(back->geometry.origin_mm[a], img.geometry.origin_mm[a]) << a;
    EXPECT_EQ(back->geometry.spacing_mm[a], img.geometry.spacing_mm[a]) << a;
  }
  EXPECT_EQ(back->geometry.direction, img.geometry.direction);
  EXPECT_EQ(back->data, img.data);
  // A label map: unsigned short, the same geometry lines; a double of 17 digits stays exact in NRRD.
  LabelImage labels = RandomLabels(PhantomLikeGeometry(), 9);
  labels.geometry.origin_mm.x() = 0.1 + 0.2;  // 0.30000000000000004
  ASSERT_TRUE(WriteLabelImage(labels, Path("l.nrrd")).ok());
  const std::string label_header = Header(Slurp(Path("l.nrrd")));
  EXPECT_NE(label_header.find("\ntype: unsigned short\n"), std::string::npos) << label_header;
  EXPECT_NE(label_header.find("\nspace origin: (0.30000000000000004,-39.6875,-24.675)\n"), std::string::npos)
      << label_header;
  auto labels_back = ReadLabelImage(Path("l.nrrd"));
  ASSERT_TRUE(labels_back.ok()) << labels_back.error().ToString();
  EXPECT_EQ(labels_back->geometry.origin_mm, labels.geometry.origin_mm);
  EXPECT_EQ(labels_back->data, labels.data);
}

// MetaImage: ITK's keys, the numbers as typed (ITK's writer printed Offset z as -24.675000000000001),
// TransformMatrix column by column, AnatomicalOrientation as ITK names the flipped axes (from L, from
// A, from S); read back to the bit.
TEST_F(VolumeIo, MetaImageHeaderIsExact) {
  const ScalarImage img = RandomScalar(PhantomLikeGeometry(), 5);
  ASSERT_TRUE(WriteScalarImage(img, Path("v.mha")).ok());
  const std::string file = Slurp(Path("v.mha"));
  const std::string header = file.substr(0, file.find("ElementDataFile = LOCAL\n") + 24);
  for (const char* line : {"ObjectType = Image\n", "\nNDims = 3\n", "\nCompressedData = True\n",
                           "\nTransformMatrix = -1 0 0 0 1 0 0 0 -1\n", "\nOffset = -39.6875 -39.6875 -24.675\n",
                           "\nAnatomicalOrientation = LAS\n", "\nElementSpacing = 0.625 0.625 1.05\n",
                           "\nDimSize = 10 4 2\n", "\nElementType = MET_FLOAT\n", "\nElementDataFile = LOCAL\n"})
    EXPECT_NE(header.find(line), std::string::npos) << "no line " << line << " in\n" << header;
  EXPECT_EQ(header.find("00000"), std::string::npos) << header;
  auto back = ReadScalarImage(Path("v.mha"));
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(back->geometry.origin_mm, img.geometry.origin_mm);
  EXPECT_EQ(back->geometry.spacing_mm, img.geometry.spacing_mm);
  EXPECT_EQ(back->geometry.direction, img.geometry.direction);
  EXPECT_EQ(back->data, img.data);
  const LabelImage labels = RandomLabels(PhantomLikeGeometry(), 9);
  ASSERT_TRUE(WriteLabelImage(labels, Path("l.mha")).ok());
  EXPECT_NE(Slurp(Path("l.mha")).find("\nElementType = MET_USHORT\n"), std::string::npos);
  auto labels_back = ReadLabelImage(Path("l.mha"));
  ASSERT_TRUE(labels_back.ok()) << labels_back.error().ToString();
  EXPECT_EQ(labels_back->data, labels.data);
}

TEST_F(VolumeIo, NiftiSaysMillimetresAndReadsBackItsFloatsAsWritten) {
  for (const char* name : {"v.nii", "v.nii.gz"}) {
    SCOPED_TRACE(name);
    const ScalarImage img = RandomScalar(PhantomLikeGeometry(), 5);
    ASSERT_TRUE(WriteScalarImage(img, Path(name)).ok());
    const std::vector<char> h = NiftiHeader(Path(name));
    EXPECT_EQ(h[123] & 0x07, 2) << "xyzt_units: spatial unit NIFTI_UNITS_MM (2), got " << int(h[123]);
    // The float32 fields hold the floats nearest the values (RAS: x and y negated).
    float qoffset[3], pixdim[4];
    std::memcpy(qoffset, h.data() + 268, sizeof qoffset);
    std::memcpy(pixdim, h.data() + 76, sizeof pixdim);
    EXPECT_EQ(qoffset[0], 39.6875f);
    EXPECT_EQ(qoffset[2], -24.675f);
    EXPECT_EQ(pixdim[3], 1.05f);
    // Read back: the decimal that the float was written from, to the bit (not -24.674999237060547).
    auto back = ReadScalarImage(Path(name));
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(back->geometry.origin_mm[a], img.geometry.origin_mm[a]) << a;
      EXPECT_EQ(back->geometry.spacing_mm[a], img.geometry.spacing_mm[a]) << a;
    }
    EXPECT_EQ(back->geometry.direction, img.geometry.direction);
    EXPECT_EQ(back->data, img.data);
  }
  // A double that needs more than a float's digits comes back as its float's decimal (volume_io.h).
  LabelImage labels = RandomLabels(PhantomLikeGeometry(), 9);
  labels.geometry.origin_mm.x() = 0.1 + 0.2;
  ASSERT_TRUE(WriteLabelImage(labels, Path("l.nii.gz")).ok());
  auto labels_back = ReadLabelImage(Path("l.nii.gz"));
  ASSERT_TRUE(labels_back.ok()) << labels_back.error().ToString();
  EXPECT_EQ(labels_back->geometry.origin_mm.x(), 0.3);
  EXPECT_EQ(labels_back->geometry.origin_mm.z(), -24.675);
}

// A third-party reader (VTK's vtkNrrdReader and vtkNIFTIImageReader, python3-vtk9) finds the same
// origin and spacing: skipped without it, except in CI.
TEST_F(VolumeIo, VtkReadsTheWrittenOriginAndSpacing) {
  const char* ci = std::getenv("CI");
  const bool in_ci = ci && std::string(ci) == "true";
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  if (std::system((python + " -c 'import vtkmodules.vtkIOImage' >/dev/null 2>&1").c_str()) != 0) {
    if (in_ci) ADD_FAILURE() << "python3-vtk9 is missing (tools/install_deps.sh installs it)";
    else GTEST_SKIP() << "python3-vtk9 not installed";
  }
  ImageGeometry g = PhantomLikeGeometry();
  g.direction.setIdentity();  // VTK's image data has no direction: origin and spacing only
  const ScalarImage img = RandomScalar(g, 5);
  ASSERT_TRUE(WriteScalarImage(img, Path("v.nrrd")).ok());
  ASSERT_TRUE(WriteScalarImage(img, Path("v.nii.gz")).ok());
  ASSERT_TRUE(WriteScalarImage(img, Path("v.mha")).ok());
  // NRRD and MetaImage: VTK's origin and spacing as repr() (shortest round trip). NIfTI: VTK keeps the sform apart
  // (RAS); its translation column and the spacing are the float32 values.
  const std::string script =
      "from vtkmodules.vtkIOImage import vtkNrrdReader, vtkNIFTIImageReader, vtkMetaImageReader\n"
      "r = vtkNrrdReader(); r.SetFileName('" + Path("v.nrrd") + "'); r.Update(); o = r.GetOutput()\n"
      "print(*[repr(v) for v in o.GetOrigin() + o.GetSpacing() + o.GetDimensions()])\n"
      "r = vtkMetaImageReader(); r.SetFileName('" + Path("v.mha") + "'); r.Update(); o = r.GetOutput()\n"
      "print(*[repr(v) for v in o.GetOrigin() + o.GetSpacing() + o.GetDimensions()])\n"
      "n = vtkNIFTIImageReader(); n.SetFileName('" + Path("v.nii.gz") + "'); n.Update(); m = n.GetSFormMatrix()\n"
      "print(*[repr(m.GetElement(i, 3)) for i in range(3)], *[repr(v) for v in n.GetOutput().GetSpacing()],"
      " n.GetNIFTIHeader().GetXYZTUnits() & 7)\n";
  std::FILE* pipe = popen((python + " -c \"" + script + "\" 2>&1").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string printed;
  char buffer[512];
  while (size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) printed.append(buffer, n);
  EXPECT_EQ(pclose(pipe), 0) << printed;
  // Expected: the values written above; for NIfTI the floats nearest them, printed as doubles.
  const auto float_text = [](float f) {
    char t[64];
    std::snprintf(t, sizeof t, "%.17g", static_cast<double>(f));
    return std::string(t);
  };
  EXPECT_EQ(printed, "-39.6875 -39.6875 -24.675 0.625 0.625 1.05 10 4 2\n"
                     "-39.6875 -39.6875 -24.675 0.625 0.625 1.05 10 4 2\n39.6875 39.6875 " +
                         float_text(-24.675f) + " 0.625 0.625 " + float_text(1.05f) + " 2\n");
}

TEST_F(VolumeIo, DicomSeriesReadsBackSortedByPositionNotByName) {
  ScalarImage img;
  img.geometry.dims = {6, 5, 7};
  img.geometry.spacing_mm = {0.625, 0.7, 1.5};
  img.geometry.origin_mm = {-20, 10.5, 3};
  img.geometry.direction = Rotation(0.0, 0.0, 0.25);  // an in-plane rotation about S
  img.data.resize(img.geometry.size());
  for (int k = 0; k < 7; ++k)
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 6; ++i) img.at(i, j, k) = static_cast<float>(1000 * k + 10 * j + i - 300);
  const std::string folder = Path("series");
  ASSERT_TRUE(WriteDicomSeries(img, folder).ok());
  // Rename so that the name order is the reverse of the position order.
  for (int k = 0; k < 7; ++k) {
    char from[32], to[32];
    std::snprintf(from, sizeof from, "slice_%04d.dcm", k);
    std::snprintf(to, sizeof to, "im%02d.dcm", 6 - k);
    fs::rename(fs::path(folder) / from, fs::path(folder) / to);
  }
  auto back = ReadScalarImage(folder);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  // DICOM stores positions and spacings as decimal strings (≤ 16 characters): 1e-4 mm suffices.
  EXPECT_EQ(back->geometry.dims, img.geometry.dims);
  EXPECT_LT((back->geometry.spacing_mm - img.geometry.spacing_mm).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((back->geometry.origin_mm - img.geometry.origin_mm).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((back->geometry.direction - img.geometry.direction).cwiseAbs().maxCoeff(), 1e-4);
  for (int k = 0; k < 7; ++k) EXPECT_EQ(back->at(2, 3, k), 1000 * k + 32 - 300) << "slice " << k;

  // A missing slice leaves uneven positions: one spacing would misplace slices, so it is an error.
  fs::remove(fs::path(folder) / "im03.dcm");
  auto gap = ReadScalarImage(folder);
  ASSERT_FALSE(gap.ok());
  ExpectOneLineNaming(gap.error(), folder);
  EXPECT_NE(gap.error().message.find("evenly spaced"), std::string::npos) << gap.error().ToString();
}

TEST_F(VolumeIo, BadFilesGiveOneLineErrorsNamingTheFile) {
  const ScalarImage img = RandomScalar(ObliqueGeometry(), 3);
  ASSERT_TRUE(WriteScalarImage(img, Path("good.nii.gz")).ok());
  ASSERT_TRUE(WriteScalarImage(img, Path("good.nrrd")).ok());
  ASSERT_TRUE(WriteScalarImage(img, Path("good.mha")).ok());
  // Truncated copies: half of each file.
  for (const char* name : {"good.nii.gz", "good.nrrd", "good.mha"}) {
    const std::string cut = Path(std::string("cut_") + name);
    fs::copy_file(Path(name), cut);
    fs::resize_file(cut, fs::file_size(cut) / 2);
  }
  std::vector<char> junk(4096);
  std::mt19937 rng(5);
  for (char& c : junk) c = static_cast<char>(rng());
  WriteBytes(Path("junk.nii"), junk);
  WriteBytes(Path("junk.nrrd"), junk);
  WriteBytes(Path("notes.txt"), {'h', 'i', '\n'});
  fs::create_directories(Path("empty_folder"));
  // An uncompressed MetaImage header whose data file holds only half of the 7·5·4 floats.
  {
    std::ofstream h(Path("short.mhd"));
    h << "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
         "DimSize = 7 5 4\nElementType = MET_FLOAT\nElementDataFile = short.raw\n";
  }
  WriteBytes(Path("short.raw"), std::vector<char>(7 * 5 * 4 * 2, 0));
  for (const char* name : {"cut_good.nii.gz", "cut_good.nrrd", "cut_good.mha", "junk.nii",
                           "junk.nrrd", "notes.txt", "missing.nii.gz", "empty_folder", "short.mhd"}) {
    SCOPED_TRACE(name);
    ::testing::internal::CaptureStderr();
    auto s = ReadScalarImage(Path(name));
    auto l = ReadLabelImage(Path(name));
    const std::string printed = ::testing::internal::GetCapturedStderr();
    ASSERT_FALSE(s.ok());
    ASSERT_FALSE(l.ok());
    ExpectOneLineNaming(s.error(), Path(name));
    ExpectOneLineNaming(l.error(), Path(name));
    EXPECT_EQ(printed, "") << "ITK printed to stderr";
  }
}

TEST_F(VolumeIo, LabelMapsMustHoldIntegersInRange) {
  ScalarImage img;
  img.geometry.dims = {3, 2, 2};
  img.data.assign(12, 2.f);
  img.data[img.geometry.LinearIndex(2, 1, 0)] = 1.5f;
  ASSERT_TRUE(WriteScalarImage(img, Path("frac.nrrd")).ok());
  auto l = ReadLabelImage(Path("frac.nrrd"));
  ASSERT_FALSE(l.ok());
  ExpectOneLineNaming(l.error(), Path("frac.nrrd"));
  EXPECT_NE(l.error().message.find("(2, 1, 0)"), std::string::npos) << l.error().ToString();
  img.data[img.geometry.LinearIndex(2, 1, 0)] = -1.f;
  ASSERT_TRUE(WriteScalarImage(img, Path("neg.mha")).ok());
  EXPECT_FALSE(ReadLabelImage(Path("neg.mha")).ok());
}

TEST_F(VolumeIo, UnsupportedOutputsFailWithoutLeavingFiles) {
  const ScalarImage img = RandomScalar(ObliqueGeometry(), 3);
  for (const char* name : {"x.mhd", "x.nhdr", "x.png", "no_such_dir/x.nii.gz"}) {
    SCOPED_TRACE(name);
    auto r = WriteScalarImage(img, Path(name));
    ASSERT_FALSE(r.ok());
    ExpectOneLineNaming(r.error(), Path(name));
  }
  EXPECT_TRUE(Listing().empty()) << Listing().front();
}

}  // namespace
}  // namespace jointsynth
