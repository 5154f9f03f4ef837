#include "voxel/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

namespace jointsynth {

std::filesystem::path TemporarySibling(const std::filesystem::path& destination) {
  static std::atomic<int> counter{0};
  const std::string name = destination.filename().string();
  const size_t dot = name.find('.', 1);  // keep every extension: ".nii.gz", ".seg.nrrd"
  const std::string stem = dot == std::string::npos ? name : name.substr(0, dot);
  const std::string ext = dot == std::string::npos ? "" : name.substr(dot);
  const std::string tmp = "." + stem + ".tmp-" + std::to_string(::getpid()) + "-" +
                          std::to_string(counter.fetch_add(1)) + ext;
  return destination.parent_path() / tmp;
}

Expected<bool> CommitTemporary(const std::filesystem::path& temporary,
                               const std::filesystem::path& destination) {
  std::error_code ec;
  std::filesystem::rename(temporary, destination, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    return Error{destination.string(), 0, "", "cannot write the file: " + ec.message()};
  }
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
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      return Error{destination.string(), 0, "", "write failed (disk full?)"};
    }
  }
  return CommitTemporary(tmp, destination);
}

}  // namespace jointsynth
