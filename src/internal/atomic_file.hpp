/// @file
/// Outputs written atomically: to a temporary file in the target's folder, flushed to disk and
/// renamed over the target, so that a full disk, an error or a kill during the write leaves the
/// previous file as it was and no partial output. Shared by every writer of voxroad (internal).
#pragma once

#include <fstream>
#include <string>

namespace voxroad::detail {

/// One output file. Write to stream(), then commit(); destroyed without a commit, it removes
/// its temporary file and leaves the target untouched. The replacement keeps the previous
/// file's permission bits. Written in place instead (write errors are still reported): a
/// target that exists and is not a regular file (a device such as /dev/null or /dev/full, a
/// named pipe), a symbolic link (renaming would replace the link), and a file in a folder where
/// no new file can be created.
class AtomicFile {
 public:
  /// @param what names the output in messages ("roadmap file", "--json", ...).
  /// @throws InputError naming `what`, the path and the reason if it cannot be created (also
  /// when the path is a folder).
  AtomicFile(const std::string& path, const std::string& what, bool binary = true);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }

  /// Flushes, syncs and renames the temporary file over the target (then syncs the folder).
  /// @throws InputError naming `what` and the path if any step fails; the temporary file is
  /// then removed and the target is as it was.
  void commit();

 private:
  std::string path_;
  std::string what_;
  std::string temp_;  // empty when writing in place
  std::ofstream out_;
  bool committed_ = false;
};

/// Writes `size` bytes to `path` atomically (AtomicFile).
void writeFileAtomically(const std::string& path, const std::string& what, const void* data,
                         std::size_t size);

}  // namespace voxroad::detail
