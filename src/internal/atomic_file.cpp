#include "internal/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "voxroad/error.hpp"

namespace voxroad::detail {
namespace {

namespace fs = std::filesystem;

/// fsync of a file or folder by path; false (errno set) if it fails.
bool syncPath(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  const int saved = errno;
  ::close(fd);
  errno = saved;
  return ok;
}

std::string folderOf(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

}  // namespace

AtomicFile::AtomicFile(const std::string& path, const std::string& what, bool binary)
    : path_(path), what_(what) {
  struct stat st {};
  const bool exists = ::stat(path.c_str(), &st) == 0;
  if (exists && S_ISDIR(st.st_mode)) {
    throwInputError(what, " '", path, "': is a folder, not a file");
  }
  if (!exists || S_ISREG(st.st_mode)) {
    static std::atomic<unsigned> counter{0};
    temp_ = path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  }
  const std::string& target = temp_.empty() ? path_ : temp_;
  out_.open(target, binary ? std::ios::out | std::ios::binary | std::ios::trunc
                           : std::ios::out | std::ios::trunc);
  if (!out_) {
    throwInputError(what, " '", path, "': cannot open for writing: ", std::strerror(errno));
  }
}

AtomicFile::~AtomicFile() {
  if (committed_ || temp_.empty()) return;
  out_.close();
  std::remove(temp_.c_str());
}

void AtomicFile::commit() {
  VOXROAD_ASSERT(!committed_, "AtomicFile committed twice");
  out_.flush();
  const bool written = static_cast<bool>(out_);
  out_.close();
  if (!written || !out_) {
    throwInputError(what_, " '", path_, "': write failed (disk full?)");
  }
  if (temp_.empty()) {
    committed_ = true;
    return;
  }
  if (!syncPath(temp_, O_RDONLY)) {
    throwInputError(what_, " '", path_, "': cannot sync to disk: ", std::strerror(errno));
  }
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    throwInputError(what_, " '", path_, "': cannot replace the file: ", std::strerror(errno));
  }
  committed_ = true;
  // The rename is durable once the folder is synced; a failure here leaves a complete file.
  syncPath(folderOf(path_), O_RDONLY | O_DIRECTORY);
}

void writeFileAtomically(const std::string& path, const std::string& what, const void* data,
                         std::size_t size) {
  AtomicFile file(path, what);
  file.stream().write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  file.commit();
}

}  // namespace voxroad::detail
