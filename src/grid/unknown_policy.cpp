#include "voxroad/grid/unknown_policy.hpp"

#include "voxroad/error.hpp"

namespace voxroad {

const char* toString(UnknownPolicy policy) {
  return policy == UnknownPolicy::kFree ? "free" : "occupied";
}

UnknownPolicy parseUnknownPolicy(const std::string& name, const std::string& what) {
  if (name == "occupied") return UnknownPolicy::kOccupied;
  if (name == "free") return UnknownPolicy::kFree;
  throwInputError(what, ": expected 'occupied' or 'free', got '", name, "'");
}

}  // namespace voxroad
