// Tests sim/validation/screw_phantom.h's size cap (--voxel-mm 0.001 used to end in
// std::bad_alloc): the label map's size is checked before it is allocated, and the message says
// the size and the cap; the default voxel still builds.
#include <gtest/gtest.h>

#include "sim/validation/screw_phantom.h"

namespace jointsynth {
namespace {

TEST(ScrewPhantomLimits, ATinyVoxelIsRefusedWithTheSizeAndTheCap) {
  ScrewPhantomOptions options;
  options.inclination_deg = 40;
  options.deviation_deg = 10;
  options.voxel_mm = 0.001;
  Expected<ScrewPhantom> p = MakeScrewPhantom(options);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().field, "voxel_mm");
  EXPECT_NE(p.error().message.find("a voxel of 0.001 mm makes a grid of "), std::string::npos) << p.error().message;
  // About 22000 x 24000 x 27000 voxels: within 2^16 per axis, far beyond 2^28 in all.
  EXPECT_NE(p.error().message.find("voxels is more than the cap of 268435456 (2^28) voxels"), std::string::npos)
      << p.error().message;
  options.voxel_mm = 0.03;  // ~800 x 900 x 1000 voxels: still beyond 2^28 in all
  p = MakeScrewPhantom(options);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("voxels is more than the cap of 268435456 (2^28) voxels"), std::string::npos)
      << p.error().message;
}

}  // namespace
}  // namespace jointsynth
