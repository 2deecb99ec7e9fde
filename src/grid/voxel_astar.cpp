#include "voxroad/grid/voxel_astar.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>

#include "voxroad/error.hpp"

namespace voxroad {
namespace {

/// One of the 26 moves with its cost (voxel units) and the voxels of its 2x2(x2) block that
/// must be free besides the source (offsets relative to the source, target included).
struct Move {
  int dx = 0, dy = 0, dz = 0;
  double cost = 0.0;
  std::ptrdiff_t offset = 0;
  int check_count = 0;
  std::ptrdiff_t check[7] = {};
};

/// Node state, one byte per voxel: 0 = never reached; otherwise the low bits hold the move
/// that reached it (index + 1, or kStartMark) and kClosed marks an expanded voxel.
constexpr std::uint8_t kStartMark = 27;
constexpr std::uint8_t kClosed = 0x80;
constexpr std::uint8_t kParentMask = 0x7f;

struct HeapEntry {
  double f;
  double g;
  std::uint32_t index;
};

/// Heap order (std heaps keep the "largest" on top): smallest f first; among equal f the larger
/// g (closer to the goal), then the smaller linear index. This is a total order on the entries
/// ever pushed, so the expansion order does not depend on the heap implementation.
struct WorseEntry {
  bool operator()(const HeapEntry& a, const HeapEntry& b) const {
    if (a.f != b.f) return a.f > b.f;
    if (a.g != b.g) return a.g < b.g;
    return a.index > b.index;
  }
};

std::vector<Move> buildMoves(const OccupancyGrid& grid) {
  const std::ptrdiff_t sx = 1, sy = grid.nx(),
                       sz = static_cast<std::ptrdiff_t>(grid.nx()) * grid.ny();
  std::vector<Move> moves;
  moves.reserve(26);
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        Move m;
        m.dx = dx;
        m.dy = dy;
        m.dz = dz;
        m.cost = std::sqrt(static_cast<double>(dx * dx + dy * dy + dz * dz));
        m.offset = dx * sx + dy * sy + dz * sz;
        // The block voxels besides the source are the targets of the moves that use a
        // non-empty subset of this move's non-zero components. The full move comes first
        // because its target is the voxel most likely to be blocked.
        const int full = (dx != 0 ? 1 : 0) | (dy != 0 ? 2 : 0) | (dz != 0 ? 4 : 0);
        m.check[m.check_count++] = m.offset;
        for (int mask = 1; mask < full; ++mask) {
          if ((mask & ~full) != 0) continue;
          m.check[m.check_count++] =
              ((mask & 1) ? dx : 0) * sx + ((mask & 2) ? dy : 0) * sy + ((mask & 4) ? dz : 0) * sz;
        }
        moves.push_back(m);
      }
    }
  }
  return moves;
}

}  // namespace

std::optional<VoxelPath> voxelAStar(const OccupancyGrid& grid, const Voxel& start,
                                    const Voxel& goal) {
  if (!grid.isFree(start) || !grid.isFree(goal)) return std::nullopt;
  const std::size_t n = grid.size();
  const std::uint8_t* cells = grid.cells().data();
  const std::vector<Move> moves = buildMoves(grid);

  // g is read only where state != 0, so it is left uninitialised: for a large map only the
  // pages the search touches are ever materialised.
  std::unique_ptr<double[]> g(new double[n]);
  std::vector<std::uint8_t> state(n, 0);
  std::vector<HeapEntry> heap;
  const WorseEntry worse;

  auto heuristic = [&goal](int x, int y, int z) {
    const double dx = x - goal.x, dy = y - goal.y, dz = z - goal.z;
    return std::sqrt(dx * dx + dy * dy + dz * dz);
  };

  const auto start_index = static_cast<std::uint32_t>(grid.linearIndex(start));
  const auto goal_index = static_cast<std::uint32_t>(grid.linearIndex(goal));
  g[start_index] = 0.0;
  state[start_index] = kStartMark;
  heap.push_back({heuristic(start.x, start.y, start.z), 0.0, start_index});

  bool found = false;
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), worse);
    const HeapEntry e = heap.back();
    heap.pop_back();
    // Entries are pushed only on strict improvement, so a stale entry always pops after the
    // node was closed through its better entry.
    if (state[e.index] & kClosed) continue;
    state[e.index] |= kClosed;
    if (e.index == goal_index) {
      found = true;
      break;
    }
    const Voxel v = grid.voxelOfIndex(e.index);
    for (std::size_t mi = 0; mi < moves.size(); ++mi) {
      const Move& m = moves[mi];
      const int x = v.x + m.dx, y = v.y + m.dy, z = v.z + m.dz;
      // The block lies inside the bounding box of source and target, so one check suffices.
      if (!grid.inside(x, y, z)) continue;
      const std::size_t next = e.index + m.offset;
      if (state[next] & kClosed) continue;
      bool blocked = false;
      for (int c = 0; c < m.check_count && !blocked; ++c) {
        blocked = cells[e.index + m.check[c]] != kFree;
      }
      if (blocked) continue;
      const double g_next = e.g + m.cost;
      if (state[next] != 0 && !(g_next < g[next])) continue;
      g[next] = g_next;
      state[next] = static_cast<std::uint8_t>(mi + 1);
      heap.push_back({g_next + heuristic(x, y, z), g_next, static_cast<std::uint32_t>(next)});
      std::push_heap(heap.begin(), heap.end(), worse);
    }
  }
  if (!found) return std::nullopt;

  VoxelPath path;
  for (std::size_t cur = goal_index;;) {
    path.voxels.push_back(grid.voxelOfIndex(cur));
    const std::uint8_t parent = state[cur] & kParentMask;
    if (parent == kStartMark) break;
    VOXROAD_ASSERT(parent >= 1 && parent <= 26, "A* parent chain is broken");
    cur -= moves[parent - 1].offset;
  }
  std::reverse(path.voxels.begin(), path.voxels.end());
  VOXROAD_ASSERT(path.voxels.front() == start, "A* path does not begin at the start voxel");
  path.length_m = g[goal_index] * grid.resolutionM();
  return path;
}

}  // namespace voxroad
