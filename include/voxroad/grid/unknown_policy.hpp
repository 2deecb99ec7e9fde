/// @file
/// What a map reader makes of cells that the source map marks as unknown (neither free nor
/// occupied), and how a roadmap records it.
#pragma once

#include <string>

namespace voxroad {

/// What unknown cells of a source map become in the grid.
enum class UnknownPolicy {
  kOccupied,  ///< unknown is occupied (safe default: a planner never enters unmapped space)
  kFree,      ///< unknown is free
};

/// "occupied" or "free".
const char* toString(UnknownPolicy policy);

/// The policy named "occupied" or "free". @throws InputError naming `what` and the text.
UnknownPolicy parseUnknownPolicy(const std::string& name,
                                 const std::string& what = "unknown policy");

}  // namespace voxroad
