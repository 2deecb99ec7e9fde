#include "voxroad/io/pointcloud_reader.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <sstream>
#include <vector>

#include "file_util.hpp"
#include "point_cloud_files.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

constexpr double kMaxVoxels = 2147483648.0;  // 2^31

template <typename... Args>
[[noreturn]] void fail(const std::string& path, const Args&... details) {
  io_detail::failPointCloud(path, details...);
}

enum class CloudFormat { kPcd, kPly };

CloudFormat formatOf(const std::string& path) {
  const std::string ext = io_detail::lower(std::filesystem::path(path).extension().string());
  if (ext == ".pcd") return CloudFormat::kPcd;
  if (ext == ".ply") return CloudFormat::kPly;
  fail(path, "unsupported extension '", ext, "' (expected .pcd or .ply)");
}

bool insideBox(const Vec3& p, const AlignedBox& box) {
  return (p.array() >= box.lo.array()).all() && (p.array() <= box.hi.array()).all();
}

void checkOptions(const PointCloudOptions& options) {
  if (!std::isfinite(options.resolution_m) || !(options.resolution_m > 0.0)) {
    throwInputError("PointCloudOptions.resolution_m: required, must be positive and finite, got ",
                    options.resolution_m);
  }
  if (!std::isfinite(options.padding_m) || options.padding_m < 0.0) {
    throwInputError("PointCloudOptions.padding_m: must be >= 0 and finite, got ",
                    options.padding_m);
  }
  if (options.crop_m) {
    const AlignedBox& box = *options.crop_m;
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(box.lo[a]) || !std::isfinite(box.hi[a]) || !(box.lo[a] < box.hi[a])) {
        throwInputError(
            "PointCloudOptions.crop_m: need finite corners with lo < hi on every axis, "
            "got lo (",
            box.lo.transpose(), ") hi (", box.hi.transpose(), ")");
      }
    }
  }
}

}  // namespace

OccupancyGrid readPointCloud(const std::string& path, const PointCloudOptions& options,
                             PointCloudStats* stats) {
  checkOptions(options);
  const CloudFormat format = formatOf(path);

  // The points in file order; the ones kept are compacted to the front.
  std::vector<Vec3> points =
      format == CloudFormat::kPcd ? io_detail::readPcdPoints(path) : io_detail::readPlyPoints(path);
  const std::size_t count = points.size();
  PointCloudStats found;
  found.points_read = count;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  std::size_t kept = 0;
  for (const Vec3& p : points) {
    if (!p.allFinite()) {
      ++found.points_non_finite;
      continue;
    }
    if (options.crop_m && !insideBox(p, *options.crop_m)) {
      ++found.points_cropped;
      continue;
    }
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    points[kept++] = p;
  }
  points.resize(kept);
  found.points_used = points.size();
  if (points.empty()) {
    fail(path, "no point left (", count, " read, ", found.points_non_finite, " non-finite, ",
         found.points_cropped, " outside crop_m)");
  }

  if (options.on_warning && found.points_non_finite > 0) {
    std::ostringstream note;
    note << "point cloud '" << path << "': " << count << " points read; dropped "
         << found.points_non_finite << " with a NaN or infinite coordinate";
    options.on_warning(note.str());
  }

  const double res = options.resolution_m;
  const Vec3 corner_m = lo - Vec3::Constant(options.padding_m);
  std::array<double, 3> n{};
  for (int a = 0; a < 3; ++a) {
    const double extent_voxels = (hi[a] + options.padding_m - corner_m[a]) / res;
    const double last_point_voxel = std::floor((hi[a] - corner_m[a]) / res);
    n[a] = std::max({1.0, std::ceil(extent_voxels), last_point_voxel + 1.0});
  }
  if (n[0] * n[1] * n[2] > kMaxVoxels) {
    fail(path, "the grid would have ", n[0], " x ", n[1], " x ", n[2], " voxels at ", res,
         " m (limit 2^31); use a coarser resolution_m or a crop_m");
  }
  if (n[0] * n[1] * n[2] > static_cast<double>(options.max_voxels)) {
    fail(path, "the grid would have ", n[0], " x ", n[1], " x ", n[2], " voxels at ", res,
         " m, more than the limit of ", options.max_voxels,
         " (PointCloudOptions::max_voxels, --max-voxels); use a coarser resolution_m or a "
         "crop_m");
  }
  OccupancyGrid grid(static_cast<int>(n[0]), static_cast<int>(n[1]), static_cast<int>(n[2]), res,
                     corner_m);
  for (const Vec3& p : points) {
    Voxel v = grid.voxelOf(p);
    v.x = std::clamp(v.x, 0, grid.nx() - 1);
    v.y = std::clamp(v.y, 0, grid.ny() - 1);
    v.z = std::clamp(v.z, 0, grid.nz() - 1);
    const std::size_t i = grid.linearIndex(v);
    if (grid.at(i) == kFree) ++found.occupied_voxels;
    grid.set(i, kOccupied);
  }
  if (stats) *stats = found;
  return grid;
}

}  // namespace voxroad
