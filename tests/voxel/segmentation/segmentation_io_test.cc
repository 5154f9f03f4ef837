#include "voxel/segmentation/segmentation_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "voxel/imaging/volume_io.h"

namespace jointsynth {
namespace {

LabelImage SmallLabels() {
  LabelImage l;
  l.geometry.dims = {5, 4, 3};
  l.geometry.spacing_mm = {0.5, 0.75, 1.25};
  l.geometry.origin_mm = {-10.0, 20.5, 3.0};
  l.data.assign(l.geometry.size(), 0);
  l.at(1, 1, 1) = 2;
  l.at(3, 2, 1) = 2;
  l.at(4, 3, 2) = 4;
  l.at(0, 0, 0) = 9;  // not in the structure table
  return l;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Dir() {
  const std::string dir = (std::filesystem::path(JOINTSYNTH_BINARY_DIR) / "test_out" / "segmentation_io").string();
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(SegmentationIoTest, SegNrrdCarriesSlicerSegmentMetadata) {
  const std::string bytes = FormatSegNrrd(SmallLabels(), DefaultStructures());
  const std::string header = bytes.substr(0, bytes.find("\n\n"));
  EXPECT_EQ(header.rfind("NRRD0004\n", 0), 0u);
  EXPECT_NE(header.find("type: unsigned short\n"), std::string::npos);
  EXPECT_NE(header.find("sizes: 5 4 3\n"), std::string::npos);
  EXPECT_NE(header.find("space: left-posterior-superior\n"), std::string::npos);
  EXPECT_NE(header.find("space directions: (0.5,0,0) (0,0.75,0) (0,0,1.25)\n"), std::string::npos);
  EXPECT_NE(header.find("space origin: (-10,20.5,3)\n"), std::string::npos);
  EXPECT_NE(header.find("space units: \"mm\" \"mm\" \"mm\"\n"), std::string::npos);  // the volume writer's header
  // Five table structures (labels 1–5) then the unlisted label 9, all on layer 0.
  EXPECT_NE(header.find("Segment3_Name:=talus cartilage\n"), std::string::npos);
  EXPECT_NE(header.find("Segment3_LabelValue:=4\n"), std::string::npos);
  EXPECT_NE(header.find("Segment3_Layer:=0\n"), std::string::npos);
  EXPECT_NE(header.find("Segment3_Color:=0.3 0.9 0.3\n"), std::string::npos);
  EXPECT_NE(header.find("Segment1_Extent:=1 3 1 2 1 1\n"), std::string::npos);
  EXPECT_NE(header.find("Segment0_Extent:=0 -1 0 -1 0 -1\n"), std::string::npos);  // empty
  EXPECT_NE(header.find("Segment5_Name:=label 9\n"), std::string::npos);
  EXPECT_NE(header.find("Segmentation_MasterRepresentation:=Binary labelmap\n"), std::string::npos);
  // The same input gives the same bytes (gzip without a time stamp).
  EXPECT_EQ(bytes, FormatSegNrrd(SmallLabels(), DefaultStructures()));
}

TEST(SegmentationIoTest, ItkReadsTheSegNrrdBack) {
  const std::string path = Dir() + "/small.seg.nrrd";
  ASSERT_TRUE(WriteSegmentation(SmallLabels(), DefaultStructures(), path).ok());
  Expected<LabelImage> back = ReadLabelImage(path);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  const LabelImage want = SmallLabels();
  EXPECT_EQ(back->data, want.data);
  EXPECT_EQ(back->geometry.dims, want.geometry.dims);
  EXPECT_TRUE(back->geometry.spacing_mm.isApprox(want.geometry.spacing_mm, 1e-12));
  EXPECT_TRUE(back->geometry.origin_mm.isApprox(want.geometry.origin_mm, 1e-12));
  // The ITK-SNAP label file sits alongside.
  const std::string txt = Slurp(Dir() + "/small.label.txt");
  EXPECT_NE(txt.find("ITK-SnAP Label Description File"), std::string::npos);
  EXPECT_NE(txt.find("    4    77  230   77        0.5  1  1    \"talus cartilage\"\n"), std::string::npos) << txt;
}

TEST(SegmentationIoTest, OtherExtensionsGoThroughVolumeIo) {
  const std::string path = Dir() + "/small.nii.gz";
  ASSERT_TRUE(WriteSegmentation(SmallLabels(), DefaultStructures(), path).ok());
  Expected<LabelImage> back = ReadLabelImage(path);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(back->data, SmallLabels().data);
  EXPECT_TRUE(std::filesystem::exists(Dir() + "/small.label.txt"));
  EXPECT_EQ(LabelDescriptionPath("a/b.seg.nrrd"), "a/b.label.txt");
  EXPECT_EQ(LabelDescriptionPath("b.nii"), "b.label.txt");
}

}  // namespace
}  // namespace jointsynth
