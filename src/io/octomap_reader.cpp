#include "voxroad/io/octomap_reader.hpp"

#include <octomap/AbstractOcTree.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>
#include <octomap/OcTreeStamped.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>

#include "voxroad/error.hpp"

namespace voxroad {
namespace {

constexpr std::uint8_t kUnknownCell = 2;
constexpr std::int64_t kMaxVoxels = std::int64_t{1} << 31;
/// Tolerance, in voxels, when a metric box is snapped to voxel boundaries.
constexpr double kSnapToleranceVoxels = 1e-6;

constexpr const char* kBinaryHeader = "# Octomap OcTree binary file";
constexpr const char* kFullHeader = "# Octomap OcTree file";

/// Throws InputError "OctoMap '<path>': <details>".
template <typename... Args>
[[noreturn]] void fail(const std::string& path, const Args&... details) {
  throwInputError("OctoMap '", path, "': ", details...);
}

enum class TreeFormat { kBinary, kFull };

std::string printable(const std::string& s) {
  constexpr std::size_t kMax = 40;
  std::string out;
  for (char c : s.substr(0, kMax)) {
    out += (c >= 32 && c < 127) ? c : '?';
  }
  if (s.size() > kMax) out += "...";
  return out;
}

/// Checks that the file exists and is readable and tells .bt from .ot by its first line.
TreeFormat sniffFormat(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail(path, "file not found");
  if (std::filesystem::is_directory(path, ec)) fail(path, "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open the file for reading");
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line == kBinaryHeader) return TreeFormat::kBinary;
  if (line == kFullHeader) return TreeFormat::kFull;
  fail(path, "not an OctoMap file: first line is '", printable(line), "', expected '",
       kBinaryHeader, "' (.bt) or '", kFullHeader, "' (.ot)");
}

std::unique_ptr<octomap::AbstractOcTree> loadTree(const std::string& path, TreeFormat format) {
  if (format == TreeFormat::kBinary) {
    auto tree = std::make_unique<octomap::OcTree>(0.1);
    std::ifstream in(path, std::ios::binary);
    if (!in || !tree->readBinary(in)) {
      fail(path, "cannot parse the binary tree (bad header, corrupt or truncated data)");
    }
    return tree;
  }
  std::unique_ptr<octomap::AbstractOcTree> abstract(octomap::AbstractOcTree::read(path));
  if (!abstract) {
    fail(path,
         "cannot parse the tree (bad header, corrupt or truncated data, or a tree type unknown "
         "to this OctoMap build)");
  }
  return abstract;
}

void checkBox(const AlignedBox& box, const char* option) {
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(box.lo[a]) || !std::isfinite(box.hi[a]) || !(box.lo[a] < box.hi[a])) {
      throwInputError(option, ": need finite corners with lo < hi on every axis, got lo (",
                      box.lo.transpose(), ") hi (", box.hi.transpose(), ")");
    }
  }
}

/// Half-open box of tree voxel indices (index = key - 2^(depth-1); voxel i spans
/// [i * res, (i + 1) * res)).
struct IndexBox {
  std::array<std::int64_t, 3> lo{};
  std::array<std::int64_t, 3> hi{};
  std::int64_t extent(int a) const { return hi[a] - lo[a]; }
};

/// Dense three-state grid (free, occupied, unknown) of the tree voxels in an IndexBox.
struct NativeCells {
  IndexBox box;
  std::vector<std::uint8_t> cells;
  std::uint8_t at(std::int64_t x, std::int64_t y, std::int64_t z) const {
    if (x < box.lo[0] || y < box.lo[1] || z < box.lo[2] || x >= box.hi[0] || y >= box.hi[1] ||
        z >= box.hi[2]) {
      return kUnknownCell;
    }
    return cells[static_cast<std::size_t>(
        (x - box.lo[0]) + box.extent(0) * ((y - box.lo[1]) + box.extent(1) * (z - box.lo[2])))];
  }
};

void checkVoxelCount(const std::string& path, std::int64_t nx, std::int64_t ny, std::int64_t nz,
                     double resolution_m, std::uint64_t max_voxels) {
  const double count = static_cast<double>(nx) * static_cast<double>(ny) * static_cast<double>(nz);
  if (count > static_cast<double>(kMaxVoxels)) {
    fail(path, "the grid would have ", nx, " x ", ny, " x ", nz, " voxels at ", resolution_m,
         " m (limit 2^31); give a smaller OctomapOptions.crop_m or a coarser resolution_m");
  }
  if (count > static_cast<double>(max_voxels)) {
    fail(path, "the grid would have ", nx, " x ", ny, " x ", nz, " voxels at ", resolution_m,
         " m, more than the limit of ", max_voxels,
         " (OctomapOptions::max_voxels, --max-voxels); give a smaller crop_m or a coarser "
         "resolution_m");
  }
}

/// Fills the cells of `native` covered by the tree's leaves.
template <class Tree>
void rasteriseLeaves(const Tree& tree, NativeCells& native) {
  const unsigned depth = tree.getTreeDepth();
  const std::int64_t key_offset = std::int64_t{1} << (depth - 1);
  const IndexBox& box = native.box;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const octomap::OcTreeKey key = it.getIndexKey();
    const std::int64_t size = std::int64_t{1} << (depth - it.getDepth());
    std::array<std::int64_t, 3> lo{};
    std::array<std::int64_t, 3> hi{};
    bool empty = false;
    for (int a = 0; a < 3; ++a) {
      const std::int64_t first = static_cast<std::int64_t>(key[a]) - key_offset;
      lo[a] = std::max(first, box.lo[a]) - box.lo[a];
      hi[a] = std::min(first + size, box.hi[a]) - box.lo[a];
      empty = empty || lo[a] >= hi[a];
    }
    if (empty) continue;
    const std::uint8_t value = tree.isNodeOccupied(*it) ? kOccupied : kFree;
    for (std::int64_t z = lo[2]; z < hi[2]; ++z) {
      for (std::int64_t y = lo[1]; y < hi[1]; ++y) {
        const std::size_t row = static_cast<std::size_t>(box.extent(0) * (y + box.extent(1) * z));
        std::fill(native.cells.begin() + static_cast<std::ptrdiff_t>(row + lo[0]),
                  native.cells.begin() + static_cast<std::ptrdiff_t>(row + hi[0]), value);
      }
    }
  }
}

/// For each output voxel along one axis, the half-open range of tree voxel indices it overlaps.
std::vector<std::array<std::int64_t, 2>> overlapRanges(int count, double corner_m,
                                                       double resolution_m,
                                                       double tree_resolution_m) {
  std::vector<std::array<std::int64_t, 2>> ranges(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const double a = (corner_m + i * resolution_m) / tree_resolution_m;
    const double b = (corner_m + (i + 1) * resolution_m) / tree_resolution_m;
    const auto first = static_cast<std::int64_t>(std::floor(a + kSnapToleranceVoxels));
    const auto last = static_cast<std::int64_t>(std::ceil(b - kSnapToleranceVoxels));
    ranges[static_cast<std::size_t>(i)] = {first, std::max(last, first + 1)};
  }
  return ranges;
}

}  // namespace

namespace {

// The grid of an occupancy tree of any node type (OcTree, ColorOcTree, OcTreeStamped: their
// occupancy is the same log-odds test).
template <class Tree>
OccupancyGrid gridOfTree(const std::string& path, const Tree* tree, const OctomapOptions& options,
                         OctomapStats* stats) {
  const double tree_res = tree->getResolution();
  if (!std::isfinite(tree_res) || !(tree_res > 0.0)) {
    fail(path, "invalid tree resolution ", tree_res);
  }
  const unsigned depth = tree->getTreeDepth();
  const std::int64_t key_offset = std::int64_t{1} << (depth - 1);

  OctomapStats found;
  found.tree_resolution_m = tree_res;
  IndexBox known{{INT64_MAX, INT64_MAX, INT64_MAX}, {INT64_MIN, INT64_MIN, INT64_MIN}};
  for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
    if (tree->isNodeOccupied(*it)) {
      ++found.occupied_leaves;
    } else {
      ++found.free_leaves;
    }
    const octomap::OcTreeKey key = it.getIndexKey();
    const std::int64_t size = std::int64_t{1} << (depth - it.getDepth());
    for (int a = 0; a < 3; ++a) {
      const std::int64_t first = static_cast<std::int64_t>(key[a]) - key_offset;
      known.lo[a] = std::min(known.lo[a], first);
      known.hi[a] = std::max(known.hi[a], first + size);
    }
  }
  if (found.occupied_leaves + found.free_leaves == 0) {
    fail(path, "the tree has no leaves (an empty map)");
  }

  NativeCells native;
  AlignedBox box_m;
  if (options.crop_m) {
    box_m = *options.crop_m;
    for (int a = 0; a < 3; ++a) {
      native.box.lo[a] =
          static_cast<std::int64_t>(std::floor(box_m.lo[a] / tree_res + kSnapToleranceVoxels));
      native.box.hi[a] = std::max(
          native.box.lo[a] + 1,
          static_cast<std::int64_t>(std::ceil(box_m.hi[a] / tree_res - kSnapToleranceVoxels)));
    }
  } else {
    native.box = known;
    for (int a = 0; a < 3; ++a) {
      box_m.lo[a] = static_cast<double>(known.lo[a]) * tree_res;
      box_m.hi[a] = static_cast<double>(known.hi[a]) * tree_res;
    }
  }
  checkVoxelCount(path, native.box.extent(0), native.box.extent(1), native.box.extent(2), tree_res,
                  options.max_voxels);
  native.cells.assign(
      static_cast<std::size_t>(native.box.extent(0) * native.box.extent(1) * native.box.extent(2)),
      kUnknownCell);
  rasteriseLeaves(*tree, native);

  const std::uint8_t unknown_value =
      options.unknown == UnknownPolicy::kOccupied ? kOccupied : kFree;
  const bool resample = options.resolution_m > 0.0 && options.resolution_m != tree_res;
  if (!resample) {
    const Vec3 corner_m(static_cast<double>(native.box.lo[0]) * tree_res,
                        static_cast<double>(native.box.lo[1]) * tree_res,
                        static_cast<double>(native.box.lo[2]) * tree_res);
    OccupancyGrid grid(static_cast<int>(native.box.extent(0)),
                       static_cast<int>(native.box.extent(1)),
                       static_cast<int>(native.box.extent(2)), tree_res, corner_m);
    std::vector<std::uint8_t>& cells = grid.cells();
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const std::uint8_t c = native.cells[i];
      if (c == kUnknownCell) ++found.unknown_voxels;
      cells[i] = c == kUnknownCell ? unknown_value : c;
    }
    if (stats) *stats = found;
    return grid;
  }

  const double res = options.resolution_m;
  std::array<std::int64_t, 3> n{};
  for (int a = 0; a < 3; ++a) {
    n[a] = std::max<std::int64_t>(
        1, static_cast<std::int64_t>(
               std::ceil((box_m.hi[a] - box_m.lo[a]) / res - kSnapToleranceVoxels)));
  }
  checkVoxelCount(path, n[0], n[1], n[2], res, options.max_voxels);
  OccupancyGrid grid(static_cast<int>(n[0]), static_cast<int>(n[1]), static_cast<int>(n[2]), res,
                     box_m.lo);
  std::array<std::vector<std::array<std::int64_t, 2>>, 3> ranges;
  for (int a = 0; a < 3; ++a) {
    ranges[a] = overlapRanges(static_cast<int>(n[a]), box_m.lo[a], res, tree_res);
  }
  for (int z = 0; z < grid.nz(); ++z) {
    for (int y = 0; y < grid.ny(); ++y) {
      for (int x = 0; x < grid.nx(); ++x) {
        bool occupied = false;
        bool unknown = false;
        for (std::int64_t kz = ranges[2][z][0]; kz < ranges[2][z][1] && !occupied; ++kz) {
          for (std::int64_t ky = ranges[1][y][0]; ky < ranges[1][y][1] && !occupied; ++ky) {
            for (std::int64_t kx = ranges[0][x][0]; kx < ranges[0][x][1] && !occupied; ++kx) {
              const std::uint8_t c = native.at(kx, ky, kz);
              occupied = c == kOccupied;
              unknown = unknown || c == kUnknownCell;
            }
          }
        }
        std::uint8_t value = occupied ? kOccupied : kFree;
        if (!occupied && unknown) {
          ++found.unknown_voxels;
          value = unknown_value;
        }
        grid.set(grid.linearIndex(x, y, z), value);
      }
    }
  }
  if (stats) *stats = found;
  return grid;
}

}  // namespace

OccupancyGrid readOctomap(const std::string& path, const OctomapOptions& options,
                          OctomapStats* stats) {
  if (!std::isfinite(options.resolution_m) || options.resolution_m < 0.0) {
    throwInputError(
        "OctomapOptions.resolution_m: must be 0 (the tree's resolution) or positive, "
        "got ",
        options.resolution_m);
  }
  if (options.unknown != UnknownPolicy::kOccupied && options.unknown != UnknownPolicy::kFree) {
    throwInputError("OctomapOptions.unknown: must be UnknownPolicy::kOccupied or kFree, got ",
                    static_cast<int>(options.unknown));
  }
  if (options.crop_m) checkBox(*options.crop_m, "OctomapOptions.crop_m");

  const std::unique_ptr<octomap::AbstractOcTree> tree = loadTree(path, sniffFormat(path));
  if (const auto* t = dynamic_cast<const octomap::OcTree*>(tree.get())) {
    return gridOfTree(path, t, options, stats);
  }
  if (const auto* t = dynamic_cast<const octomap::ColorOcTree*>(tree.get())) {
    return gridOfTree(path, t, options, stats);
  }
  if (const auto* t = dynamic_cast<const octomap::OcTreeStamped*>(tree.get())) {
    return gridOfTree(path, t, options, stats);
  }
  fail(path, "tree type '", tree->getTreeType(),
       "' is not supported (OcTree, ColorOcTree and OcTreeStamped occupancy trees can be read)");
}

}  // namespace voxroad
