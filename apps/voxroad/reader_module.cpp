// The entry point of one optional reader module (tool_modules.hpp), built once per reader
// with VOXROAD_MODULE_IO_OCTOMAP, VOXROAD_MODULE_IO_PCL or VOXROAD_MODULE_IO_MESH.
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <type_traits>

#include "tool_modules.hpp"

namespace {

/// Third-party readers print lines of their own (OctoMap: "Reading binary octree type OcTree",
/// PCL's console warnings): while one reads, stdout and stderr go to /dev/null, so that the
/// tool's output stays its own. The reader's failures come back as errors the tool prints.
class SilencedOutput {
 public:
  SilencedOutput() {
    flushAll();
    null_ = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (null_ < 0) return;
    saved_out_ = ::dup(STDOUT_FILENO);
    saved_err_ = ::dup(STDERR_FILENO);
    if (saved_out_ >= 0) ::dup2(null_, STDOUT_FILENO);
    if (saved_err_ >= 0) ::dup2(null_, STDERR_FILENO);
  }
  ~SilencedOutput() {
    flushAll();
    if (saved_out_ >= 0) {
      ::dup2(saved_out_, STDOUT_FILENO);
      ::close(saved_out_);
    }
    if (saved_err_ >= 0) {
      ::dup2(saved_err_, STDERR_FILENO);
      ::close(saved_err_);
    }
    if (null_ >= 0) ::close(null_);
  }
  SilencedOutput(const SilencedOutput&) = delete;
  SilencedOutput& operator=(const SilencedOutput&) = delete;

 private:
  static void flushAll() {
    std::cout.flush();
    std::cerr.flush();
    std::fflush(stdout);
    std::fflush(stderr);
  }
  int null_ = -1, saved_out_ = -1, saved_err_ = -1;
};

}  // namespace

// Defines entry point `name` (a ReaderEntry<voxroad::Options>) that calls voxroad::read.
#define VOXROAD_READER_ENTRY(name, Options, read)                                             \
  extern "C" __attribute__((visibility("default"))) bool name(                                \
      const std::string& path, const voxroad::Options& options, voxroad::OccupancyGrid& grid, \
      voxroad::cli::ModuleError& error) {                                                     \
    const SilencedOutput quiet;                                                               \
    return voxroad::cli::runInModule(error, [&] { grid = voxroad::read(path, options); });    \
  }                                                                                           \
  static_assert(std::is_same_v<decltype(&name), voxroad::cli::ReaderEntry<voxroad::Options>>, \
                "the entry point must match the tool's ReaderEntry")

#if VOXROAD_MODULE_IO_OCTOMAP
#include "voxroad/io/octomap_reader.hpp"
VOXROAD_READER_ENTRY(voxroad_read_octomap_v1, OctomapOptions, readOctomap);
#endif

#if VOXROAD_MODULE_IO_PCL
#include "voxroad/io/pointcloud_reader.hpp"
VOXROAD_READER_ENTRY(voxroad_read_point_cloud_v1, PointCloudOptions, readPointCloud);
#endif

#if VOXROAD_MODULE_IO_MESH
#include "voxroad/io/mesh_reader.hpp"
VOXROAD_READER_ENTRY(voxroad_read_mesh_v1, MeshOptions, readMesh);
#endif
