#include "voxel/support/atomic_file.h"

#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>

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
  const std::string name = destination.filename().string();
  const size_t dot = name.find('.', 1);  // keep every extension: ".nii.gz", ".seg.nrrd"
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

Expected<bool> WriteFileAtomic(const std::filesystem::path& destination, std::string_view contents) {
  const std::filesystem::path tmp = TemporarySibling(destination);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      return Error{destination.string(), 0, "",
                   std::string("cannot create the file: ") + std::strerror(errno)};
    }
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) {
      out.close();
      DiscardTemporary(tmp);
      return Error{destination.string(), 0, "", "write failed (disk full?)"};
    }
  }
  return CommitTemporary(tmp, destination);
}

}  // namespace jointsynth
