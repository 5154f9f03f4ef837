// Tests for voxel/support/atomic_file.h: atomic writes, and no temporary left behind when the process dies
// on a catchable signal (the run report's animation debris after an internal error's abort).
#include "voxel/support/atomic_file.h"

#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace jointsynth {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("jointsynth_atomic_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

int CountEntries(const fs::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(AtomicFileTest, WriteReplacesAndLeavesNoTemporary) {
  const fs::path dir = FreshDir("write");
  ASSERT_TRUE(WriteFileAtomic(dir / "a.txt", "one").ok());
  ASSERT_TRUE(WriteFileAtomic(dir / "a.txt", "two").ok());
  std::ifstream in(dir / "a.txt");
  std::string text;
  in >> text;
  EXPECT_EQ(text, "two");
  EXPECT_EQ(CountEntries(dir), 1);
}

TEST(AtomicFileTest, TemporaryKeepsEveryExtension) {
  const fs::path t = TemporarySibling("out/labels.nii.gz");
  EXPECT_EQ(t.parent_path(), fs::path("out"));
  EXPECT_EQ(t.filename().string().rfind(".labels.tmp-", 0), 0u) << t;
  EXPECT_TRUE(t.string().ends_with(".nii.gz")) << t;
  DiscardTemporary(t);
}

TEST(AtomicFileTest, DiscardRemovesTheFile) {
  const fs::path dir = FreshDir("discard");
  const fs::path t = TemporarySibling(dir / "x.bin");
  std::ofstream(t) << "partial";
  ASSERT_TRUE(fs::exists(t));
  DiscardTemporary(t);
  EXPECT_FALSE(fs::exists(t));
}

// A child process opens two temporaries, commits one, and dies on `signal_number` with the other
// still open: the committed file stays, the open temporary is gone.
void ExpectNoDebrisAfterSignal(int signal_number, const std::string& name) {
  const fs::path dir = FreshDir(name);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const fs::path kept = TemporarySibling(dir / "kept.txt");
    std::ofstream(kept) << "done";
    if (!CommitTemporary(kept, dir / "kept.txt").ok()) ::_exit(10);
    const fs::path open = TemporarySibling(dir / "animation.mp4");
    std::ofstream(open) << "half an animation";
    if (signal_number == SIGABRT) std::abort();
    std::raise(signal_number);
    ::_exit(11);  // not reached
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the child exited with " << WEXITSTATUS(status);
  EXPECT_EQ(WTERMSIG(status), signal_number);  // the handler re-raises: the exit status is unchanged
  EXPECT_TRUE(fs::exists(dir / "kept.txt"));
  EXPECT_EQ(CountEntries(dir), 1) << "a temporary was left in " << dir;
}

TEST(AtomicFileTest, AbortLeavesNoTemporary) { ExpectNoDebrisAfterSignal(SIGABRT, "abort"); }
TEST(AtomicFileTest, TerminateLeavesNoTemporary) { ExpectNoDebrisAfterSignal(SIGTERM, "term"); }
TEST(AtomicFileTest, InterruptLeavesNoTemporary) { ExpectNoDebrisAfterSignal(SIGINT, "int"); }

}  // namespace
}  // namespace jointsynth
