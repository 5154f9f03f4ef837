// Tests voxel/imaging/scan_phantom.h's noise bound (a sigma of 1e308 used to write ±inf into
// every voxel): sigma must lie in [0, 1e6], so every intensity stays finite in float32.
#include <cmath>
#include <initializer_list>

#include <gtest/gtest.h>

#include "voxel/imaging/scan_phantom.h"

namespace jointsynth {
namespace {

TEST(ScanPhantomLimits, NoiseSigmaIsBounded) {
  PhantomOptions options;
  options.dims = {16, 16, 8};
  for (double sigma : std::initializer_list<double>{1e308, 1e7, INFINITY, NAN, -1.0}) {
    options.noise_sigma = sigma;
    Expected<ScanPhantom> p = MakeScanPhantom(options);
    ASSERT_FALSE(p.ok()) << sigma;
    EXPECT_EQ(p.error().field, "noise_sigma");
  }
  options.noise_sigma = 1e6;  // the bound itself: every voxel finite
  Expected<ScanPhantom> p = MakeScanPhantom(options);
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  for (float v : p->image.data) ASSERT_TRUE(std::isfinite(v));
}

}  // namespace
}  // namespace jointsynth
