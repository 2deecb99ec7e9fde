#include "voxroad/grid/free_components.hpp"

#include <limits>

#include "voxroad/error.hpp"

namespace voxroad {

namespace {

// Root of i with path halving. Every parent link points to a smaller index, so roots are the
// smallest index of their set.
std::int32_t findRoot(std::int32_t* parent, std::int32_t i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

void unite(std::int32_t* parent, std::int32_t a, std::int32_t b) {
  a = findRoot(parent, a);
  b = findRoot(parent, b);
  if (a < b) {
    parent[b] = a;
  } else if (b < a) {
    parent[a] = b;
  }
}

}  // namespace

FreeComponents labelFreeComponents(const OccupancyGrid& grid) {
  if (grid.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    throwInputError("labelFreeComponents: the grid has ", grid.size(),
                    " voxels, more than the supported 2^31 - 1");
  }
  FreeComponents out;
  out.label.assign(grid.size(), -1);
  std::int32_t* parent = out.label.data();
  const std::uint8_t* cells = grid.cells().data();
  const int nx = grid.nx(), ny = grid.ny(), nz = grid.nz();
  const std::int32_t sy = nx, sz = nx * ny;
  // Pass 1: union each free voxel with its free -x, -y, -z neighbours (already visited).
  std::int32_t i = 0;
  for (int z = 0; z < nz; ++z) {
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < nx; ++x, ++i) {
        if (cells[i] != kFree) continue;
        parent[i] = i;
        // A voxel joined to its -x neighbour inherits its set directly (the common case).
        if (x > 0 && cells[i - 1] == kFree) parent[i] = parent[i - 1];
        if (y > 0 && cells[i - sy] == kFree) unite(parent, i, i - sy);
        if (z > 0 && cells[i - sz] == kFree) unite(parent, i, i - sz);
      }
    }
  }
  // Pass 2 (in place): parent[i] is a smaller index of the same set, which by then already holds
  // the final label of the set (roots, the smallest index of each set, open a new label).
  const std::int32_t n = static_cast<std::int32_t>(grid.size());
  for (i = 0; i < n; ++i) {
    if (cells[i] != kFree) continue;
    const std::int32_t p = parent[i];
    if (p == i) {
      parent[i] = out.count++;
      out.voxel_count.push_back(1);
    } else {
      parent[i] = parent[p];
      ++out.voxel_count[static_cast<std::size_t>(parent[i])];
    }
  }
  return out;
}

}  // namespace voxroad
