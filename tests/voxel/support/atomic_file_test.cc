// Tests for voxel/support/atomic_file.h: atomic writes, and no temporary left behind when the process dies
// on a catchable signal (the run report's animation debris after an internal error's abort).
#include "voxel/support/atomic_file.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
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

// Only the format's extension follows ".tmp-": a doubled ".nii.nii" there made the NIfTI library
// write another file than the temporary (it strips one ".nii").
TEST(AtomicFileTest, TemporaryEndsInTheFormatsExtension) {
  const auto name = [](const std::string& destination) {
    const fs::path t = TemporarySibling(destination);
    DiscardTemporary(t);
    const std::string n = t.filename().string();
    return n.substr(0, n.find(".tmp-")) + "|" + n.substr(n.find('.', n.find(".tmp-") + 1));
  };
  EXPECT_EQ(name("scan.nii.nii"), ".scan.nii|.nii");
  EXPECT_EQ(name("a/b.v2.nii.gz"), ".b.v2|.nii.gz");
  EXPECT_EQ(name("labels.SEG.NRRD"), ".labels|.SEG.NRRD");
  EXPECT_EQ(name("plot.dofs.svg"), ".plot.dofs|.svg");
  const fs::path plain = TemporarySibling("state");
  EXPECT_EQ(plain.filename().string().rfind(".state.tmp-", 0), 0u) << plain;
  EXPECT_EQ(plain.filename().string().find('.', 1), std::string(".state").size()) << plain;
  DiscardTemporary(plain);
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

// In a child with a file size limit of `limit_bytes` (SIGXFSZ ignored, as the tool does): runs `body`
// and exits with its result (0 for true).
int InChildWithLimit(size_t limit_bytes, const std::function<bool()>& body) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    struct rlimit limit {limit_bytes, limit_bytes};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    ::_exit(body() ? 0 : 1);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 100 + WTERMSIG(status);
}

TEST(AtomicFileTest, AShortWriteIsAnErrorNamingTheFileAndLeavesNothing) {
  const fs::path dir = FreshDir("short");
  const std::string big(64 << 10, 'x');
  EXPECT_EQ(InChildWithLimit(4096, [&] {
              Expected<bool> w = WriteFileAtomic(dir / "big.txt", big);
              return !w.ok() && w.error().file == (dir / "big.txt").string() &&
                     w.error().message.rfind("write failed: File too large", 0) == 0;
            }),
            0);
  EXPECT_EQ(CountEntries(dir), 0);
}

TEST(AtomicFileTest, MemoryFileReadsBackWhatAWriterByNameWrote) {
  const fs::path dir = FreshDir("memory");
  Expected<MemoryFile> m = MemoryFile::Create(dir / "plot.svg");
  ASSERT_TRUE(m.ok()) << m.error().ToString();
  {
    std::FILE* f = std::fopen(m->path().c_str(), "wb");  // as PLplot opens its file
    ASSERT_NE(f, nullptr);
    std::fputs("<svg>", f);
    std::fputs("</svg>\n", f);
    std::fclose(f);
  }
  Expected<std::string> bytes = m->Contents();
  ASSERT_TRUE(bytes.ok());
  EXPECT_EQ(*bytes, "<svg></svg>\n");
  EXPECT_EQ(CountEntries(dir), 0);  // nothing on disk until the caller writes it
  // Under a file size limit the memory file is cut at the limit: taken as a failed write.
  EXPECT_EQ(InChildWithLimit(1024, [&] {
              Expected<MemoryFile> c = MemoryFile::Create(dir / "big.png");
              if (!c.ok()) return false;
              std::FILE* f = std::fopen(c->path().c_str(), "wb");
              const std::string chunk(4096, 'p');
              std::fwrite(chunk.data(), 1, chunk.size(), f);
              std::fclose(f);
              Expected<std::string> got = c->Contents();
              return !got.ok() && got.error().file == (dir / "big.png").string();
            }),
            0);
}

TEST(AtomicFileTest, AppendCutsBackAFailedAppend) {
  const fs::path dir = FreshDir("append");
  ASSERT_TRUE(AppendToFile(dir / "j.txt", "line one\n").ok());
  ASSERT_TRUE(AppendToFile(dir / "j.txt", "line two\n").ok());
  EXPECT_EQ(fs::file_size(dir / "j.txt"), 18u);
  EXPECT_EQ(InChildWithLimit(24, [&] { return !AppendToFile(dir / "j.txt", std::string(100, 'z') + "\n").ok(); }), 0);
  EXPECT_EQ(fs::file_size(dir / "j.txt"), 18u);  // not 24: the partial line was cut back
  EXPECT_FALSE(AppendToFile(dir, "x").ok());     // a folder
}

TEST(AtomicFileTest, OutputFoldersAndTheLinksThatCannotBeOne) {
  const fs::path dir = FreshDir("folders");
  EXPECT_TRUE(MakeOutputFolder(dir / "a" / "b").ok());
  EXPECT_TRUE(fs::is_directory(dir / "a" / "b"));
  EXPECT_TRUE(MakeOutputFolder(dir / "a" / "b").ok());  // already there
  fs::create_symlink("loop", dir / "loop");
  fs::create_symlink("gone/away", dir / "dangling");
  std::ofstream(dir / "file") << "x";
  Expected<bool> loop = MakeOutputFolder(dir / "loop");
  ASSERT_FALSE(loop.ok());
  EXPECT_EQ(loop.error().file, (dir / "loop").string());
  EXPECT_NE(loop.error().message.find("points to itself"), std::string::npos) << loop.error().message;
  Expected<bool> dangling = MakeOutputFolder(dir / "dangling");
  ASSERT_FALSE(dangling.ok());
  EXPECT_NE(dangling.error().message.find("dangling symbolic link (to 'gone/away'"), std::string::npos);
  Expected<bool> file = MakeOutputFolder(dir / "file");
  ASSERT_FALSE(file.ok());
  EXPECT_NE(file.error().message.find("is not a folder"), std::string::npos);
  EXPECT_FALSE(MakeOutputFolder(dir / "file" / "sub").ok());
  EXPECT_FALSE(CheckOutputPath(dir / "a").has_value());
  EXPECT_FALSE(CheckOutputPath(dir / "missing").has_value());
  EXPECT_TRUE(CheckOutputPath(dir / "loop").has_value());
}

TEST(AtomicFileTest, LeftoversOfDeadProcessesAreRemovedOthersKept) {
  const fs::path dir = FreshDir("leftovers");
  fs::create_directories(dir / "plots" / "deep" / "deeper");
  const std::string dead = "99999999";  // above any pid_max: no such process
  for (const fs::path& p : {dir / (".animation.tmp-" + dead + "-0.mp4"), dir / "plots" / (".dofs.tmp-" + dead + "-3.svg"),
                            dir / "plots" / "deep" / (".x.tmp-" + dead + "-1")})
    std::ofstream(p) << "partial";
  const fs::path mine = dir / (".mine.tmp-" + std::to_string(::getpid()) + "-7.csv");
  const fs::path too_deep = dir / "plots" / "deep" / "deeper" / (".y.tmp-" + dead + "-2.csv");
  std::ofstream(mine) << "live";
  std::ofstream(too_deep) << "far";
  std::ofstream(dir / "path.tmp-1-2.csv") << "not ours: no leading dot";
  std::ofstream(dir / ".hidden.csv") << "a user's file";
  Expected<int> removed = RemoveLeftoverTemporaries(dir);
  ASSERT_TRUE(removed.ok());
  EXPECT_EQ(*removed, 3);
  EXPECT_TRUE(fs::exists(mine));  // this process is alive
  EXPECT_TRUE(fs::exists(too_deep));  // depth 2 by default
  EXPECT_TRUE(fs::exists(dir / "path.tmp-1-2.csv"));
  EXPECT_TRUE(fs::exists(dir / ".hidden.csv"));
  EXPECT_EQ(*RemoveLeftoverTemporaries(dir / "nowhere"), 0);
}

TEST(AtomicFileTest, AbortLeavesNoTemporary) { ExpectNoDebrisAfterSignal(SIGABRT, "abort"); }
TEST(AtomicFileTest, TerminateLeavesNoTemporary) { ExpectNoDebrisAfterSignal(SIGTERM, "term"); }
TEST(AtomicFileTest, InterruptLeavesNoTemporary) { ExpectNoDebrisAfterSignal(SIGINT, "int"); }

}  // namespace
}  // namespace jointsynth
