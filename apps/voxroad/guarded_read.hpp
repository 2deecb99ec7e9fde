// A map reader run in a child process under a time and a memory limit, for third-party
// importers that can loop or grow without bound on a malformed file (assimp on a COLLADA
// index list with a non-integer token did both). The tool then answers with an error instead.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad::cli {

/// Limits of a guarded read.
struct ReadLimits {
  double time_limit_s = 600.0;  ///< wall time of the child (> 0)
  /// Memory the child may add to the address space it starts with (bytes); 0: three quarters
  /// of the machine's physical memory.
  std::uint64_t memory_bytes = 0;
};

/// Runs `read` in a child process and returns its grid. `what` names the file in messages
/// ("mesh 'x.dae'"); `time_flag` / `memory_flag` name the options that set the limits. The lines
/// that `read` appends to `*notes` in the child (the reader's warnings) are appended to `*notes`
/// here too (null: none).
/// @throws InputError with read's own message when it throws one, or naming the limit that
/// stopped the child; std::runtime_error when the child cannot be started.
OccupancyGrid readInChild(const std::string& what, const std::function<OccupancyGrid()>& read,
                          const ReadLimits& limits, const std::string& time_flag,
                          const std::string& memory_flag,
                          std::vector<std::string>* notes = nullptr);

}  // namespace voxroad::cli
