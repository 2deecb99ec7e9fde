// The only translation unit of voxroad that includes PCL headers (they are slow to compile).
#include "voxroad/io/pointcloud_reader.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <sstream>
#include <vector>

#include "voxroad/error.hpp"

namespace voxroad {
namespace {

constexpr double kMaxVoxels = 2147483648.0;  // 2^31

/// Throws InputError "point cloud '<path>': <details>".
template <typename... Args>
[[noreturn]] void fail(const std::string& path, const Args&... details) {
  throwInputError("point cloud '", path, "': ", details...);
}

enum class CloudFormat { kPcd, kPly };

CloudFormat formatOf(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".pcd") return CloudFormat::kPcd;
  if (ext == ".ply") return CloudFormat::kPly;
  fail(path, "unsupported extension '", ext, "' (expected .pcd or .ply)");
}

void checkReadable(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail(path, "file not found");
  if (std::filesystem::is_directory(path, ec)) fail(path, "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open the file for reading");
  if (in.peek() == std::ifstream::traits_type::eof()) fail(path, "the file is empty");
}

/// Byte offset and type of one coordinate field.
struct CoordinateField {
  std::uint32_t offset = 0;
  bool is_double = false;
};

CoordinateField findField(const std::string& path, const pcl::PCLPointCloud2& cloud,
                          const char* name) {
  for (const pcl::PCLPointField& f : cloud.fields) {
    if (f.name != name) continue;
    if (f.datatype == pcl::PCLPointField::FLOAT32 && f.offset + 4 <= cloud.point_step) {
      return {f.offset, false};
    }
    if (f.datatype == pcl::PCLPointField::FLOAT64 && f.offset + 8 <= cloud.point_step) {
      return {f.offset, true};
    }
    fail(path, "field '", name, "' has PCL datatype ", static_cast<int>(f.datatype),
         " (only float32 and float64 coordinates are supported)");
  }
  fail(path, "no field '", name, "' (the cloud needs x, y and z fields)");
}

/// Reads a PCD header alone and rejects what PCL 1.13's full reader would crash on (a header
/// without fields, e.g. a text file named .pcd) or cannot use (no x / y / z, no points).
void checkPcdHeader(const std::string& path) {
  pcl::PCDReader reader;
  pcl::PCLPointCloud2 header;
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  int version = 0;
  int data_type = 0;
  unsigned int data_index = 0;
  int status = -1;
  try {
    status = reader.readHeader(path, header, origin, orientation, version, data_type, data_index);
  } catch (const std::exception& e) {
    // PCL 1.13 lets std::out_of_range out of a header with a SIZE of 0 (fuzzing).
    fail(path, "PCL's PCD reader failed on the header (", e.what(), ")");
  }
  if (status < 0) {
    fail(path, "PCL's PCD reader failed on the header (malformed or not a PCD file)");
  }
  if (header.fields.empty()) fail(path, "the PCD header has no FIELDS (not a PCD file?)");
  for (const char* name : {"x", "y", "z"}) {
    const bool present =
        std::any_of(header.fields.begin(), header.fields.end(),
                    [name](const pcl::PCLPointField& f) { return f.name == name; });
    if (!present) fail(path, "no field '", name, "' (the cloud needs x, y and z fields)");
  }
  if (static_cast<std::size_t>(header.width) * header.height == 0) {
    fail(path, "no point left (the PCD header declares 0 points)");
  }
}

/// Before PCL reads (its header reader already allocates for every declared point): the file
/// must be able to hold the points its text header declares. Binary data takes the fields'
/// SIZE x COUNT bytes per point after the header, ASCII at least a digit and a separator per
/// point; compressed data is left to PCL.
void checkPcdPointCount(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::uint64_t width = 0, height = 1, points = 0, point_bytes = 0, header_bytes = 0;
  std::vector<std::uint64_t> sizes, counts;
  std::string line, data;
  for (int n = 0; n < 64 && std::getline(in, line); ++n) {
    header_bytes += line.size() + 1;
    std::istringstream words(line);
    std::string key;
    words >> key;
    std::uint64_t v = 0;
    if (key == "WIDTH") words >> width;
    if (key == "HEIGHT") words >> height;
    if (key == "POINTS") words >> points;
    if (key == "SIZE") {
      while (words >> v)
        sizes.push_back(v);
    }
    if (key == "COUNT") {
      while (words >> v)
        counts.push_back(v);
    }
    if (key == "DATA") {
      words >> data;
      break;
    }
  }
  if (points == 0) points = width * height;
  for (std::size_t i = 0; i < sizes.size(); ++i)
    point_bytes += sizes[i] * (i < counts.size() ? counts[i] : 1);
  std::error_code ec;
  const std::uint64_t file_bytes = std::filesystem::file_size(path, ec);
  if (ec || points == 0) return;
  const std::uint64_t needed = data == "binary"  ? header_bytes + points * point_bytes
                               : data == "ascii" ? 2 * points - 1
                                                 : 0;
  if (needed > file_bytes) {
    fail(path, "the PCD header declares ", points, " points, more than the ", file_bytes,
         " bytes of the file can hold");
  }
}

double readCoordinate(const std::uint8_t* point, const CoordinateField& field) {
  if (field.is_double) {
    double v = 0.0;
    std::memcpy(&v, point + field.offset, sizeof v);
    return v;
  }
  float v = 0.0f;
  std::memcpy(&v, point + field.offset, sizeof v);
  return v;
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
  checkReadable(path);

  if (format == CloudFormat::kPcd) {
    checkPcdPointCount(path);
    checkPcdHeader(path);
  }
  pcl::PCLPointCloud2 cloud;
  int status = -1;
  try {
    status = format == CloudFormat::kPcd ? pcl::io::loadPCDFile(path, cloud)
                                         : pcl::io::loadPLYFile(path, cloud);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    fail(path, "PCL's ", format == CloudFormat::kPcd ? "PCD" : "PLY", " reader failed (", e.what(),
         ")");
  }
  if (status < 0) {
    fail(path, "PCL's ", format == CloudFormat::kPcd ? "PCD" : "PLY",
         " reader failed (malformed header, unsupported encoding, or truncated data)");
  }
  const std::size_t count = static_cast<std::size_t>(cloud.width) * cloud.height;
  if (cloud.point_step == 0 ||
      cloud.row_step < static_cast<std::uint64_t>(cloud.width) * cloud.point_step ||
      cloud.data.size() < static_cast<std::size_t>(cloud.row_step) * cloud.height) {
    fail(path, "inconsistent cloud layout from PCL (", cloud.width, " x ", cloud.height,
         " points, point step ", cloud.point_step, ", row step ", cloud.row_step, ", ",
         cloud.data.size(), " data bytes)");
  }
  const std::array<CoordinateField, 3> fields = {
      findField(path, cloud, "x"), findField(path, cloud, "y"), findField(path, cloud, "z")};

  PointCloudStats found;
  found.points_read = count;
  std::vector<Vec3> points;
  points.reserve(count);
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (std::uint32_t r = 0; r < cloud.height; ++r) {
    const std::uint8_t* row = cloud.data.data() + static_cast<std::size_t>(r) * cloud.row_step;
    for (std::uint32_t c = 0; c < cloud.width; ++c) {
      const std::uint8_t* point = row + static_cast<std::size_t>(c) * cloud.point_step;
      const Vec3 p(readCoordinate(point, fields[0]), readCoordinate(point, fields[1]),
                   readCoordinate(point, fields[2]));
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
      points.push_back(p);
    }
  }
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
