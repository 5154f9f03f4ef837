// Tests bridge/render/shared_library.h: the one-line errors of a library or symbol that cannot be
// found, and that OSMesa is loaded on first use rather than linked: this test binary (linked with
// bridge/render like the tools) does not have libOSMesa among the libraries the dynamic loader maps
// at start (LD_TRACE_LOADED_OBJECTS, what ldd prints), and after Renderer::Create it is mapped.
#include "bridge/render/shared_library.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "bridge/render/renderer.h"

namespace jointsynth {
namespace {

std::string Slurp(const char* path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// What the dynamic loader maps for this executable at start, without running it.
std::string LibrariesMappedAtStart() {
  std::string listed;
  FILE* pipe = popen("LD_TRACE_LOADED_OBJECTS=1 /proc/self/exe 2>&1", "r");
  if (!pipe) return listed;
  char buffer[4096];
  while (size_t n = fread(buffer, 1, sizeof buffer, pipe)) listed.append(buffer, n);
  pclose(pipe);
  return listed;
}

TEST(SharedLibrary, AMissingLibraryIsAnErrorNamingItAndItsUser) {
  const Expected<void*> handle = OpenSharedLibrary("libjointsynth-no-such-library.so.7", "the test back end");
  ASSERT_FALSE(handle.ok());
  const std::string text = handle.error().ToString();
  EXPECT_EQ(text.find('\n'), std::string::npos) << text;
  EXPECT_NE(text.find("libjointsynth-no-such-library.so.7"), std::string::npos) << text;
  EXPECT_NE(text.find("the test back end needs it"), std::string::npos) << text;
}

TEST(SharedLibrary, AMissingSymbolIsAnErrorNamingIt) {
  const Expected<void*> libc = OpenSharedLibrary("libc.so.6", "the test");
  ASSERT_TRUE(libc.ok()) << libc.error().ToString();
  EXPECT_TRUE(FindSymbol(*libc, "strlen", "libc.so.6").ok());
  const Expected<void*> missing = FindSymbol(*libc, "jointsynth_no_such_symbol", "libc.so.6");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().field, "jointsynth_no_such_symbol");
  EXPECT_EQ(missing.error().file, "libc.so.6");
}

TEST(SharedLibrary, SeveralLibrariesAreSearchedInTurn) {
  const Expected<SharedLibraries> both = OpenSharedLibraries({"libc.so.6", "libm.so.6"}, "the test");
  ASSERT_TRUE(both.ok()) << both.error().ToString();
  EXPECT_TRUE(both->Find("strlen").ok());  // libc
  EXPECT_TRUE(both->Find("cbrt").ok());    // libm
  const Expected<void*> missing = both->Find("jointsynth_no_such_symbol");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("libc.so.6, libm.so.6"), std::string::npos) << missing.error().ToString();
  EXPECT_FALSE(OpenSharedLibraries({"libc.so.6", "libjointsynth-no-such-library.so.7"}, "the test").ok());
}

TEST(SharedLibrary, OsmesaIsLoadedOnFirstUseNotAtStart) {
  const std::string at_start = LibrariesMappedAtStart();
  ASSERT_NE(at_start.find("libc.so.6"), std::string::npos) << at_start;  // the listing worked
  EXPECT_EQ(at_start.find("libOSMesa"), std::string::npos) << at_start;
  EXPECT_EQ(at_start.find("libLLVM"), std::string::npos) << at_start;
  Expected<std::unique_ptr<Renderer>> renderer = Renderer::Create(16, 16, 0);
  ASSERT_TRUE(renderer.ok()) << renderer.error().ToString();
  EXPECT_NE(Slurp("/proc/self/maps").find("libOSMesa"), std::string::npos);
}

}  // namespace
}  // namespace jointsynth
