// The exports' output file: written atomically (internal/atomic_file.hpp), with failures as
// InputError naming the path.
#pragma once

#include <ostream>
#include <string>

#include "internal/atomic_file.hpp"

namespace voxroad::detail {

class OutputFile {
 public:
  /// @throws InputError naming the path if it cannot be created.
  explicit OutputFile(const std::string& path, bool binary = false)
      : file_(path, "output", binary) {}
  std::ostream& stream() { return file_.stream(); }
  /// Writes the file in place of the previous one. @throws InputError naming the path if a
  /// write failed (nothing is then left at the path but the previous file).
  void close() { file_.commit(); }

 private:
  AtomicFile file_;
};

}  // namespace voxroad::detail
