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

/// A temporary name beside `path` that nothing uses yet, created empty with O_EXCL (so a stale
/// file or a planted link is never followed or truncated); "" with errno set if none can be.
/// The name is short enough for any valid target name.
std::string createTemp(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  const fs::path target(path);
  const std::string stem = target.filename().string().substr(0, 64);
  for (int attempt = 0; attempt < 16; ++attempt) {
    const fs::path temp =
        target.parent_path() /
        ("." + stem + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd >= 0) {
      ::close(fd);
      return temp.string();
    }
    if (errno != EEXIST) return {};
  }
  return {};
}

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
    throwFileError(path, EISDIR, what, " '", path, "': is a folder, not a file");
  }
  struct stat link {};
  const bool is_link = ::lstat(path.c_str(), &link) == 0 && S_ISLNK(link.st_mode);
  // A regular file (or a new one) is replaced by rename. A symbolic link is written through
  // (renaming would replace the link itself), and so are devices and pipes.
  if (!is_link && (!exists || S_ISREG(st.st_mode))) {
    temp_ = createTemp(path);
    // A folder where no file can be created (read-only): the file is written in place.
    if (temp_.empty() && errno != EACCES && errno != EROFS) {
      const int error = errno;
      throwFileError(path, error, what, " '", path,
                     "': cannot open for writing: ", std::strerror(error));
    }
    if (!temp_.empty() && exists) ::chmod(temp_.c_str(), st.st_mode & 07777);
  }
  const std::string& target = temp_.empty() ? path_ : temp_;
  out_.open(target, binary ? std::ios::out | std::ios::binary | std::ios::trunc
                           : std::ios::out | std::ios::trunc);
  if (!out_) {
    const int error = errno;
    if (!temp_.empty()) std::remove(temp_.c_str());
    throwFileError(path, error, what, " '", path,
                   "': cannot open for writing: ", std::strerror(error));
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
    throwFileError(path_, ENOSPC, what_, " '", path_, "': write failed (disk full?)");
  }
  if (temp_.empty()) {
    committed_ = true;
    return;
  }
  if (!syncPath(temp_, O_WRONLY)) {
    const int error = errno;
    throwFileError(path_, error, what_, " '", path_,
                   "': cannot sync to disk: ", std::strerror(error));
  }
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    const int error = errno;
    throwFileError(path_, error, what_, " '", path_,
                   "': cannot replace the file: ", std::strerror(error));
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
