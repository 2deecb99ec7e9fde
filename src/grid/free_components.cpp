#include "voxroad/grid/free_components.hpp"

#include <algorithm>
#include <limits>
#include <vector>

#include "internal/disjoint_sets.hpp"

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

FreeComponentsOfVoxels freeComponentsOf(const OccupancyGrid& grid,
                                        const std::vector<std::size_t>& voxels) {
  const int nx = grid.nx(), ny = grid.ny(), nz = grid.nz();
  const std::size_t rows = static_cast<std::size_t>(ny) * static_cast<std::size_t>(nz);
  // The runs [begin, end) of free voxels of each row (y, z), rows in linear order.
  std::vector<std::pair<int, int>> runs;
  std::vector<std::size_t> row_first(rows + 1, 0);
  const std::uint8_t* cells = grid.cells().data();
  for (std::size_t row = 0; row < rows; ++row) {
    row_first[row] = runs.size();
    const std::uint8_t* line = cells + row * static_cast<std::size_t>(nx);
    for (int x = 0; x < nx;) {
      if (line[x] != kFree) {
        ++x;
        continue;
      }
      const int begin = x;
      while (x < nx && line[x] == kFree)
        ++x;
      runs.emplace_back(begin, x);
    }
  }
  row_first[rows] = runs.size();
  DisjointSets sets(runs.size());
  std::size_t count = runs.size();
  // Joins the runs of row a with those of row b that share an x (face neighbours).
  const auto joinRows = [&](std::size_t a, std::size_t b) {
    std::size_t i = row_first[a], j = row_first[b];
    while (i < row_first[a + 1] && j < row_first[b + 1]) {
      if (std::max(runs[i].first, runs[j].first) < std::min(runs[i].second, runs[j].second) &&
          sets.unite(i, j)) {
        --count;
      }
      if (runs[i].second < runs[j].second) {
        ++i;
      } else {
        ++j;
      }
    }
  };
  for (std::size_t row = 0; row < rows; ++row) {
    if (row % static_cast<std::size_t>(ny) != 0) joinRows(row - 1, row);
    if (row >= static_cast<std::size_t>(ny)) joinRows(row - static_cast<std::size_t>(ny), row);
  }
  if (count > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throwInputError("the map has ", count, " free components, more than the supported 2^31 - 1");
  }
  FreeComponentsOfVoxels out;
  out.count = static_cast<int>(count);
  // Each voxel's run (by binary search in its row), then the run's root; the roots numbered in
  // increasing order.
  std::vector<std::size_t> roots;
  roots.reserve(voxels.size());
  for (const std::size_t v : voxels) {
    if (v >= grid.size() || cells[v] != kFree) {
      throwInputError("freeComponentsOf: voxel ", v, " is not a free voxel of the ", grid.size(),
                      "-voxel map");
    }
    const std::size_t row = v / static_cast<std::size_t>(nx);
    const int x = static_cast<int>(v % static_cast<std::size_t>(nx));
    const auto first = runs.begin() + static_cast<std::ptrdiff_t>(row_first[row]);
    const auto last = runs.begin() + static_cast<std::ptrdiff_t>(row_first[row + 1]);
    const auto run = std::upper_bound(
        first, last, x, [](int value, const std::pair<int, int>& r) { return value < r.second; });
    VOXROAD_ASSERT(run != last && run->first <= x, "a free voxel lies in a run of its row");
    roots.push_back(sets.find(static_cast<std::size_t>(run - runs.begin())));
  }
  std::vector<std::size_t> ids = roots;
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  out.component.reserve(voxels.size());
  for (const std::size_t root : roots) {
    out.component.push_back(
        static_cast<int>(std::lower_bound(ids.begin(), ids.end(), root) - ids.begin()));
  }
  return out;
}

int countFreeComponents(const OccupancyGrid& grid) {
  return freeComponentsOf(grid, {}).count;
}

std::vector<std::uint64_t> packOccupancy(const OccupancyGrid& grid) {
  std::vector<std::uint64_t> bits((grid.size() + 63) / 64, 0);
  const std::uint8_t* cells = grid.cells().data();
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (cells[i] != kFree) bits[i / 64] |= std::uint64_t{1} << (i % 64);
  }
  return bits;
}

OccupancyGrid unpackOccupancy(const VoxelFrame& frame, const std::vector<std::uint64_t>& bits) {
  OccupancyGrid grid(frame);
  VOXROAD_ASSERT(bits.size() == (grid.size() + 63) / 64, "one bit per voxel");
  std::uint8_t* cells = grid.cells().data();
  for (std::size_t w = 0; w < bits.size(); ++w) {
    const std::size_t end = std::min(grid.size(), 64 * w + 64);
    for (std::size_t i = 64 * w; i < end; ++i)
      cells[i] = static_cast<std::uint8_t>((bits[w] >> (i % 64)) & 1U);
  }
  return grid;
}

std::int64_t connectedFreeVoxels(const Vec3i& dims, const std::vector<std::uint64_t>& occupied,
                                 std::size_t start) {
  if (dims.minCoeff() <= 0) {
    throwInputError("connectedFreeVoxels: dims must be positive, got ", dims.x(), " x ", dims.y(),
                    " x ", dims.z());
  }
  const auto nx = static_cast<std::size_t>(dims.x());
  const auto ny = static_cast<std::size_t>(dims.y());
  const auto nz = static_cast<std::size_t>(dims.z());
  const std::size_t voxels = nx * ny * nz;
  if (occupied.size() != (voxels + 63) / 64) {
    throwInputError("connectedFreeVoxels: ", occupied.size(), " occupancy words for ", voxels,
                    " voxels (need ", (voxels + 63) / 64, ")");
  }
  const auto bit = [](const std::vector<std::uint64_t>& bits, std::size_t i) {
    return ((bits[i / 64] >> (i % 64)) & 1U) != 0;
  };
  if (start >= voxels) {
    throwInputError("connectedFreeVoxels: start voxel ", start, " is outside the map of ", voxels,
                    " voxels");
  }
  if (bit(occupied, start)) {
    throwInputError("connectedFreeVoxels: start voxel ", start, " is occupied");
  }
  // Each pending entry is a free voxel not yet filled; filling it takes its whole run of free
  // voxels along x, and each run of free, unfilled voxels beside that run in the four rows
  // next to it (y +- 1, z +- 1) becomes one pending entry.
  std::vector<std::uint64_t> filled(occupied.size(), 0);
  const auto open = [&](std::size_t i) { return !bit(occupied, i) && !bit(filled, i); };
  std::vector<std::size_t> pending{start};
  std::int64_t count = 0;
  while (!pending.empty()) {
    const std::size_t seed = pending.back();
    pending.pop_back();
    if (!open(seed)) continue;
    const std::size_t row = seed - seed % nx;  // first voxel of the seed's row
    std::size_t lo = seed, hi = seed;          // the run is [lo, hi]
    while (lo > row && open(lo - 1))
      --lo;
    while (hi + 1 < row + nx && open(hi + 1))
      ++hi;
    for (std::size_t i = lo; i <= hi; ++i)
      filled[i / 64] |= std::uint64_t{1} << (i % 64);
    count += static_cast<std::int64_t>(hi - lo + 1);
    const std::size_t y = (row / nx) % ny, z = row / (nx * ny);
    const std::size_t rows[4] = {y > 0 ? row - nx : voxels, y + 1 < ny ? row + nx : voxels,
                                 z > 0 ? row - nx * ny : voxels,
                                 z + 1 < nz ? row + nx * ny : voxels};
    for (const std::size_t other : rows) {
      if (other == voxels) continue;
      const std::size_t shift = other - row;  // modulo 2^64: rows below wrap
      bool in_run = false;
      for (std::size_t i = lo; i <= hi; ++i) {
        const bool o = open(i + shift);
        if (o && !in_run) pending.push_back(i + shift);
        in_run = o;
      }
    }
  }
  return count;
}

}  // namespace voxroad
