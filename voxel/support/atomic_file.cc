#include "voxel/support/atomic_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <regex>
#include <string_view>

namespace jointsynth {
namespace {

// The live temporaries, in fixed storage so that a signal handler can read them without allocating.
// A slot is claimed under the mutex by writing its path and then setting `live`; the handler only
// reads slots whose `live` is set (unlink(2) is async-signal-safe).
constexpr int kSlots = 64;
constexpr size_t kPathBytes = 4096;
struct Slot {
  std::atomic<bool> live{false};
  char path[kPathBytes] = {};
};
std::array<Slot, kSlots> g_slots;
std::mutex g_slots_mutex;

extern "C" void RemoveLiveTemporariesAndReraise(int signal_number) {
  for (Slot& slot : g_slots)
    if (slot.live.load(std::memory_order_acquire)) ::unlink(slot.path);
  std::signal(signal_number, SIG_DFL);
  std::raise(signal_number);
}

void InstallHandlersOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int s : {SIGABRT, SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGSEGV, SIGBUS, SIGFPE, SIGXFSZ}) {
      struct sigaction current {};
      ::sigaction(s, nullptr, &current);
      if (current.sa_handler != SIG_DFL) continue;  // someone else (a sanitizer, a test) owns it
      struct sigaction action {};
      action.sa_handler = RemoveLiveTemporariesAndReraise;
      sigemptyset(&action.sa_mask);
      action.sa_flags = SA_RESETHAND;
      ::sigaction(s, &action, nullptr);
    }
  });
}

void Register(const std::filesystem::path& temporary) {
  const std::string text = temporary.string();
  if (text.size() + 1 > kPathBytes) return;  // best effort: such a path is not watched
  InstallHandlersOnce();
  std::lock_guard<std::mutex> lock(g_slots_mutex);
  for (Slot& slot : g_slots) {
    if (slot.live.load(std::memory_order_relaxed)) continue;
    std::memcpy(slot.path, text.c_str(), text.size() + 1);
    slot.live.store(true, std::memory_order_release);
    return;
  }
}

void Forget(const std::filesystem::path& temporary) {
  const std::string text = temporary.string();
  std::lock_guard<std::mutex> lock(g_slots_mutex);
  for (Slot& slot : g_slots)
    if (slot.live.load(std::memory_order_relaxed) && text == slot.path)
      slot.live.store(false, std::memory_order_release);
}

}  // namespace

void DiscardTemporary(const std::filesystem::path& temporary) {
  std::error_code ec;
  std::filesystem::remove(temporary, ec);
  Forget(temporary);
}

std::filesystem::path TemporarySibling(const std::filesystem::path& destination) {
  static std::atomic<int> counter{0};
  // The temporary ends in the extension that names the format: ".nii.gz" and ".seg.nrrd" whole, else
  // the last one; the rest of the name goes before ".tmp-". So "scan.nii.nii" has the temporary
  // ".scan.nii.tmp-P-N.nii": with the doubled ".nii.nii" kept, the NIfTI library (which strips one
  // ".nii") wrote ".scan.tmp-P-N.nii" beside it instead.
  const std::string name = destination.filename().string();
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  size_t dot = name.rfind('.');
  if (dot == 0) dot = std::string::npos;  // a dot file without an extension
  for (std::string_view compound : {".nii.gz", ".seg.nrrd"})
    if (lower.size() > compound.size() && lower.ends_with(compound)) dot = name.size() - compound.size();
  const std::string stem = dot == std::string::npos ? name : name.substr(0, dot);
  const std::string ext = dot == std::string::npos ? "" : name.substr(dot);
  const std::string tmp = "." + stem + ".tmp-" + std::to_string(::getpid()) + "-" +
                          std::to_string(counter.fetch_add(1)) + ext;
  const std::filesystem::path path = destination.parent_path() / tmp;
  Register(path);
  return path;
}

Expected<bool> CommitTemporary(const std::filesystem::path& temporary,
                               const std::filesystem::path& destination) {
  std::error_code ec;
  if (std::filesystem::is_directory(destination, ec)) {
    DiscardTemporary(temporary);
    return Error{destination.string(), 0, "", "is a directory; expected the path of a file to write"};
  }
  std::filesystem::rename(temporary, destination, ec);
  if (ec) {
    DiscardTemporary(temporary);
    const int e = ec.value();
    return Error{destination.string(), 0, "",
                 "cannot write the file: " + (e != 0 ? ec.message() : std::string("rename failed"))};
  }
  Forget(temporary);
  return true;
}

namespace {

Error WriteError(const std::filesystem::path& destination, const char* what, int error_number) {
  return Error{destination.string(), 0, "", std::string(what) + ": " + std::strerror(error_number)};
}

}  // namespace

Expected<bool> WriteFileAtomic(const std::filesystem::path& destination, std::string_view contents) {
  std::error_code ec;
  if (std::filesystem::is_directory(destination, ec))
    return Error{destination.string(), 0, "", "is a directory; expected the path of a file to write"};
  const std::filesystem::path tmp = TemporarySibling(destination);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int e = errno;
    Forget(tmp);
    return WriteError(destination, "cannot create the file", e);
  }
  size_t done = 0;
  while (done < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + done, contents.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {  // ENOSPC, EFBIG (a file size limit: SIGXFSZ is ignored by the tool), EIO, ...
      const int e = n < 0 ? errno : ENOSPC;
      ::close(fd);
      DiscardTemporary(tmp);
      return WriteError(destination, "write failed", e);
    }
    done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) {  // a delayed write error (NFS, quota) is reported here
    const int e = errno;
    DiscardTemporary(tmp);
    return WriteError(destination, "write failed", e);
  }
  return CommitTemporary(tmp, destination);
}

std::optional<Error> CheckOutputPath(const std::filesystem::path& path) {
  std::error_code ec;
  const std::filesystem::file_status link = std::filesystem::symlink_status(path, ec);
  if (ec || link.type() != std::filesystem::file_type::symlink) return std::nullopt;
  [[maybe_unused]] const std::filesystem::file_status followed = std::filesystem::status(path, ec);
  if (!ec) return std::nullopt;
  if (ec.value() == ELOOP)
    return Error{path.string(), 0, "", "is a symbolic link that loops (it points to itself); remove it or give another path"};
  std::error_code read_ec;
  const std::filesystem::path target = std::filesystem::read_symlink(path, read_ec);
  if (ec.value() == ENOENT)
    return Error{path.string(), 0, "", "is a dangling symbolic link (to '" + target.string() +
                                           "', which does not exist); remove it or give another path"};
  return Error{path.string(), 0, "", "is a symbolic link that cannot be followed: " + ec.message()};
}

Expected<bool> MakeOutputFolder(const std::filesystem::path& dir) {
  if (std::optional<Error> bad = CheckOutputPath(dir)) return *bad;
  std::error_code ec;
  if (std::filesystem::is_directory(dir, ec)) return true;
  if (std::filesystem::exists(dir, ec))
    return Error{dir.string(), 0, "", "exists and is not a folder; expected a folder to write into"};
  std::filesystem::create_directories(dir, ec);
  if (ec) return Error{dir.string(), 0, "", "cannot create the folder: " + ec.message()};
  if (!std::filesystem::is_directory(dir, ec))
    return Error{dir.string(), 0, "", "cannot create the folder"};
  return true;
}

Expected<bool> AppendToFile(const std::filesystem::path& path, std::string_view bytes) {
  if (std::optional<Error> bad = CheckOutputPath(path)) return *bad;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return WriteError(path, "cannot open the file to append", errno);
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return Error{path.string(), 0, "", "is not a regular file; expected a file to append to"};
  }
  const off_t before = st.st_size;
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = n < 0 ? errno : ENOSPC;
      [[maybe_unused]] const int cut = ::ftruncate(fd, before);  // freeing blocks works on a full disk
      ::close(fd);
      return WriteError(path, "write failed", e);
    }
    done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) {
    const int e = errno;
    std::error_code ec;
    std::filesystem::resize_file(path, static_cast<std::uintmax_t>(before), ec);
    return WriteError(path, "write failed", e);
  }
  return true;
}

Expected<MemoryFile> MemoryFile::Create(const std::filesystem::path& destination) {
  const int fd = ::memfd_create(destination.filename().c_str(), MFD_CLOEXEC);
  if (fd < 0) return WriteError(destination, "cannot create a file in memory to render into", errno);
  return MemoryFile(fd, "/proc/self/fd/" + std::to_string(fd), destination.string());
}

MemoryFile::MemoryFile(MemoryFile&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), path_(std::move(other.path_)), destination_(std::move(other.destination_)) {}

MemoryFile& MemoryFile::operator=(MemoryFile&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    path_ = std::move(other.path_);
    destination_ = std::move(other.destination_);
  }
  return *this;
}

MemoryFile::~MemoryFile() {
  if (fd_ >= 0) ::close(fd_);
}

Expected<std::string> MemoryFile::Contents() const {
  struct stat st {};
  if (::fstat(fd_, &st) != 0) return WriteError(destination_, "cannot read back the rendered file", errno);
  // A file size limit (ulimit -f) applies to the memfd too and cuts the library's writes there at
  // exactly the limit, silently: a file that reached it is taken as cut.
  struct rlimit limit {};
  if (::getrlimit(RLIMIT_FSIZE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY &&
      static_cast<rlim_t>(st.st_size) >= limit.rlim_cur)
    return WriteError(destination_, "write failed", EFBIG);
  std::string bytes(static_cast<size_t>(st.st_size), '\0');
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::pread(fd_, bytes.data() + done, bytes.size() - done, static_cast<off_t>(done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return WriteError(destination_, "cannot read back the rendered file", n < 0 ? errno : EIO);
    done += static_cast<size_t>(n);
  }
  return bytes;
}

Expected<int> RemoveLeftoverTemporaries(const std::filesystem::path& folder, int depth) {
  // TemporarySibling's names: "." stem ".tmp-" pid "-" counter, then the destination's extensions.
  // A temporary of a process that is still alive (another command writing there now) is kept.
  static const std::regex kPattern(R"(\..*\.tmp-([0-9]+)-[0-9]+(\..*)?)");
  const auto dead = [](const std::string& pid_text) {
    const long pid = std::strtol(pid_text.c_str(), nullptr, 10);
    if (pid <= 0 || pid > 1L << 30) return true;
    return pid != ::getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
  };
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) return 0;
  int removed = 0;
  std::filesystem::directory_iterator it(folder, ec), end;
  if (ec) return Error{folder.string(), 0, "", "cannot list the folder: " + ec.message()};
  for (; it != end; it.increment(ec)) {
    if (ec) return Error{folder.string(), 0, "", "cannot list the folder: " + ec.message()};
    const std::filesystem::path p = it->path();
    const bool is_dir = it->is_directory(ec) && !it->is_symlink(ec);
    const std::string name = p.filename().string();
    std::smatch match;
    if (std::regex_match(name, match, kPattern) && dead(match[1].str())) {
      std::filesystem::remove_all(p, ec);
      if (ec) return Error{p.string(), 0, "", "cannot remove a killed run's temporary: " + ec.message()};
      ++removed;
    } else if (is_dir && depth > 0) {
      Expected<int> inner = RemoveLeftoverTemporaries(p, depth - 1);
      if (!inner.ok()) return inner.error();
      removed += *inner;
    }
  }
  return removed;
}

}  // namespace jointsynth
