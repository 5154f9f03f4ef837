#include "voxel/support/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace jointsynth {

std::string FormatByteCount(int64_t bytes) {
  if (bytes >= 1024 * kMiB && bytes % (1024 * kMiB) == 0) return std::to_string(bytes / (1024 * kMiB)) + " GiB";
  if (bytes >= kMiB && bytes % kMiB == 0) return std::to_string(bytes / kMiB) + " MiB";
  return std::to_string(bytes) + " bytes";
}

namespace {
// The problem with a file whose stat is `st`, or "".
std::string StatProblem(const struct stat& st, int64_t cap_bytes, const std::string& what) {
  if (S_ISDIR(st.st_mode)) return "is a directory, not a " + what;
  if (!S_ISREG(st.st_mode)) return "is not a regular file (a device, FIFO or socket); expected a " + what;
  if (static_cast<int64_t>(st.st_size) > cap_bytes)
    return "is " + std::to_string(static_cast<int64_t>(st.st_size)) + " bytes, more than the cap of " +
           FormatByteCount(cap_bytes) + " for a " + what;
  return "";
}
}  // namespace

std::string InputFileProblem(const std::filesystem::path& path, int64_t cap_bytes, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) return "no such file";
    return std::string("cannot open the ") + what + ": " + std::strerror(errno);
  }
  return StatProblem(st, cap_bytes, what);
}

Expected<std::string> ReadRegularFile(const std::filesystem::path& path, int64_t cap_bytes, const std::string& what) {
  const auto fail = [&](std::string message) { return Error{path.string(), 0, "", std::move(message)}; };
  if (std::string problem = InputFileProblem(path, cap_bytes, what); !problem.empty()) return fail(problem);
  // O_NONBLOCK: if the path was swapped for a FIFO since the stat, open must not wait for a writer.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return fail("cannot open the " + what + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    return fail("cannot read the " + what + ": " + std::strerror(e));
  }
  if (std::string problem = StatProblem(st, cap_bytes, what); !problem.empty()) {
    ::close(fd);
    return fail(problem);
  }
  std::string out;
  out.resize(static_cast<size_t>(st.st_size));
  size_t got = 0;
  for (;;) {
    if (got == out.size()) {
      if (static_cast<int64_t>(out.size()) > cap_bytes) break;
      out.resize(out.size() + 4096);  // the file may have grown since the stat
    }
    const ssize_t n = ::read(fd, out.data() + got, out.size() - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      return fail("cannot read the " + what + ": " + std::strerror(e));
    }
    if (n == 0) break;
    got += static_cast<size_t>(n);
  }
  ::close(fd);
  if (static_cast<int64_t>(got) > cap_bytes)
    return fail("grew past the cap of " + FormatByteCount(cap_bytes) + " for a " + what + " while being read");
  out.resize(got);
  return out;
}

}  // namespace jointsynth
