// The only translation unit of voxroad that includes assimp headers.
#include "voxroad/io/mesh_reader.hpp"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

#include "voxroad/error.hpp"

namespace voxroad {
namespace {

constexpr double kMaxVoxels = 2147483648.0;  // 2^31
/// Downward shift of every voxel's test box, in voxels: makes boxes effectively half-open.
constexpr double kHalfOpenShiftVoxels = 1e-7;

/// Throws InputError "mesh '<path>': <details>".
template <typename... Args>
[[noreturn]] void fail(const std::string& path, const Args&... details) {
  throwInputError("mesh '", path, "': ", details...);
}

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

void checkBox(const AlignedBox& box, const char* option) {
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(box.lo[a]) || !std::isfinite(box.hi[a]) || !(box.lo[a] < box.hi[a])) {
      throwInputError(option, ": need finite corners with lo < hi on every axis, got lo (",
                      box.lo.transpose(), ") hi (", box.hi.transpose(), ")");
    }
  }
}

/// `<unit meter>` and `<up_axis>` of a COLLADA file's top-level `<asset>` element.
struct ColladaAsset {
  double unit_scale = 1.0;
  std::string up_axis = "Y_UP";  // the COLLADA default
};

/// Value of attribute `name` in the tag text `tag` (e.g. `<unit meter="0.0254"/>`), or "".
std::string attribute(const std::string& tag, const std::string& name) {
  std::size_t at = 0;
  while ((at = tag.find(name, at)) != std::string::npos) {
    const bool starts = at > 0 && std::isspace(static_cast<unsigned char>(tag[at - 1]));
    std::size_t p = at + name.size();
    while (p < tag.size() && std::isspace(static_cast<unsigned char>(tag[p])))
      ++p;
    if (starts && p < tag.size() && tag[p] == '=') {
      ++p;
      while (p < tag.size() && std::isspace(static_cast<unsigned char>(tag[p])))
        ++p;
      if (p < tag.size() && (tag[p] == '"' || tag[p] == '\'')) {
        const std::size_t end = tag.find(tag[p], p + 1);
        if (end != std::string::npos) return tag.substr(p + 1, end - p - 1);
      }
      return {};
    }
    at = p;
  }
  return {};
}

/// Reads the COLLADA `<asset>` header (assimp does not expose up axis or unit in the scene).
ColladaAsset readColladaAsset(const std::string& path) {
  ColladaAsset asset;
  std::ifstream in(path, std::ios::binary);
  std::string text(1 << 16, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  const std::size_t begin = text.find("<asset");
  if (begin == std::string::npos) return asset;
  const std::size_t end = std::min(text.find("</asset>", begin), text.size());
  const std::string head = text.substr(begin, end - begin);
  const std::size_t unit = head.find("<unit");
  if (unit != std::string::npos) {
    const std::string tag = head.substr(unit, head.find('>', unit) - unit);
    const std::string meter = attribute(tag, "meter");
    char* stop = nullptr;
    const double value = std::strtod(meter.c_str(), &stop);
    if (!meter.empty() && stop != meter.c_str() && std::isfinite(value) && value > 0.0) {
      asset.unit_scale = value;
    }
  }
  const std::size_t up = head.find("<up_axis>");
  if (up != std::string::npos) {
    const std::size_t first = up + std::string("<up_axis>").size();
    std::string value = head.substr(first, head.find('<', first) - first);
    value.erase(std::remove_if(value.begin(), value.end(),
                               [](unsigned char c) { return std::isspace(c) != 0; }),
                value.end());
    if (value == "X_UP" || value == "Y_UP" || value == "Z_UP") asset.up_axis = value;
  }
  return asset;
}

/// The first token of a COLLADA index list (`<p>`, `<v>`, `<vcount>`, `<h>`) that is not an
/// unsigned integer, with its line: assimp's COLLADA parser loops without end, its memory
/// growing, on such a token, so the file is checked before assimp reads it.
std::optional<std::pair<std::string, std::size_t>> badColladaIndex(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t at = 0;
  while ((at = text.find('<', at)) != std::string::npos) {
    std::size_t name_end = at + 1;
    while (name_end < text.size() && std::isalpha(static_cast<unsigned char>(text[name_end])))
      ++name_end;
    const std::string name = text.substr(at + 1, name_end - at - 1);
    const std::size_t close = text.find('>', at);
    if (close == std::string::npos) break;
    at = close + 1;
    if (!(name == "p" || name == "v" || name == "vcount" || name == "h") || text[close - 1] == '/')
      continue;
    const std::size_t end = std::min(text.find('<', at), text.size());
    for (std::size_t i = at; i < end;) {
      if (std::isspace(static_cast<unsigned char>(text[i]))) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j < end && !std::isspace(static_cast<unsigned char>(text[j])))
        ++j;
      const bool digits = std::all_of(text.begin() + static_cast<std::ptrdiff_t>(i),
                                      text.begin() + static_cast<std::ptrdiff_t>(j),
                                      [](unsigned char c) { return std::isdigit(c) != 0; });
      if (!digits) {
        const std::size_t line =
            1 + static_cast<std::size_t>(
                    std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(i), '\n'));
        return std::make_pair(
            "<" + name + "> holds '" + text.substr(i, std::min<std::size_t>(j - i, 40)) + "'",
            line);
      }
      i = j;
    }
    at = end;
  }
  return std::nullopt;
}

using Triangle = std::array<Vec3, 3>;

/// Separating-axis test (Akenine-Möller) of a triangle against the closed box centre ± half.
bool triangleOverlapsBox(const Triangle& t, const Vec3& centre, const Vec3& half) {
  const Vec3 v0 = t[0] - centre;
  const Vec3 v1 = t[1] - centre;
  const Vec3 v2 = t[2] - centre;
  // Box face normals.
  for (int a = 0; a < 3; ++a) {
    const double lo = std::min({v0[a], v1[a], v2[a]});
    const double hi = std::max({v0[a], v1[a], v2[a]});
    if (lo > half[a] || hi < -half[a]) return false;
  }
  const std::array<Vec3, 3> edges = {v1 - v0, v2 - v1, v0 - v2};
  const auto separated = [&](const Vec3& axis) {
    const double p0 = axis.dot(v0);
    const double p1 = axis.dot(v1);
    const double p2 = axis.dot(v2);
    const double r = half.dot(axis.cwiseAbs());
    return std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r;
  };
  // Triangle normal (a zero normal of a degenerate triangle never separates).
  if (separated(edges[0].cross(edges[1]))) return false;
  // Cross products of the box axes with the edges.
  for (int a = 0; a < 3; ++a) {
    for (const Vec3& e : edges) {
      if (separated(Vec3::Unit(a).cross(e))) return false;
    }
  }
  return true;
}

/// Collects the triangles of a node and its children in world coordinates, counting in `stats`
/// the faces it skips (points, lines, triangles with a non-finite corner).
void collectTriangles(const aiScene& scene, const aiNode& node, const Eigen::Matrix4d& parent,
                      std::vector<Triangle>& out, MeshStats& stats) {
  Eigen::Matrix4d local;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c)
      local(r, c) = static_cast<double>(node.mTransformation[r][c]);
  }
  const Eigen::Matrix4d world = parent * local;
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices == 1) ++stats.points_skipped;
      if (face.mNumIndices == 2) ++stats.lines_skipped;
      if (face.mNumIndices != 3) continue;
      Triangle t;
      bool finite = true;
      for (int k = 0; k < 3; ++k) {
        const aiVector3D& p = mesh.mVertices[face.mIndices[k]];
        const Eigen::Vector4d q = world * Eigen::Vector4d(p.x, p.y, p.z, 1.0);
        t[static_cast<std::size_t>(k)] = q.head<3>() / q.w();
        finite = finite && t[static_cast<std::size_t>(k)].allFinite();
      }
      if (finite) {
        out.push_back(t);
      } else {
        ++stats.triangles_non_finite;
      }
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) {
    collectTriangles(scene, *node.mChildren[c], world, out, stats);
  }
}

/// Marks every voxel of `grid` that triangle `t` intersects.
void voxeliseTriangle(const Triangle& t, OccupancyGrid& grid) {
  const double res = grid.resolutionM();
  const Vec3& corner = grid.cornerM();
  const Vec3 half = Vec3::Constant(0.5 * res);
  const double shift = kHalfOpenShiftVoxels * res;
  const Vec3i dims = grid.dims();
  const Vec3 lo = t[0].cwiseMin(t[1]).cwiseMin(t[2]);
  const Vec3 hi = t[0].cwiseMax(t[1]).cwiseMax(t[2]);
  // Index range (with one voxel of slack; the exact test decides) of a coordinate range.
  const auto range = [&](int a, double from, double to) {
    const double f = std::floor((from - corner[a]) / res) - 1.0;
    const double l = std::floor((to - corner[a]) / res) + 1.0;
    return std::array<int, 2>{static_cast<int>(std::max(f, 0.0)),
                              static_cast<int>(std::min(l, static_cast<double>(dims[a] - 1)))};
  };
  const auto test = [&](int x, int y, int z) {
    const Vec3 centre = grid.minCornerOf(Voxel{x, y, z}) + half - Vec3::Constant(shift);
    if (triangleOverlapsBox(t, centre, half)) grid.set(grid.linearIndex(x, y, z), kOccupied);
  };
  // Walk the columns along the normal's dominant axis w; in each column only the voxels the
  // triangle's plane crosses can intersect it.
  const Vec3 n = (t[1] - t[0]).cross(t[2] - t[0]);
  int w = 0;
  n.cwiseAbs().maxCoeff(&w);
  const int u = (w + 1) % 3;
  const int v = (w + 2) % 3;
  const std::array<int, 2> ru = range(u, lo[u], hi[u]);
  const std::array<int, 2> rv = range(v, lo[v], hi[v]);
  const std::array<int, 2> rw = range(w, lo[w], hi[w]);
  const double d = n.dot(t[0]);
  const bool use_plane = std::abs(n[w]) > 0.0;
  for (int iu = ru[0]; iu <= ru[1]; ++iu) {
    for (int iv = rv[0]; iv <= rv[1]; ++iv) {
      std::array<int, 2> column = rw;
      if (use_plane) {
        double wmin = std::numeric_limits<double>::infinity();
        double wmax = -wmin;
        for (int cu = 0; cu < 2; ++cu) {
          for (int cv = 0; cv < 2; ++cv) {
            const double pu = corner[u] + (iu + cu) * res - shift;
            const double pv = corner[v] + (iv + cv) * res - shift;
            const double pw = (d - n[u] * pu - n[v] * pv) / n[w];
            wmin = std::min(wmin, pw);
            wmax = std::max(wmax, pw);
          }
        }
        const std::array<int, 2> plane = range(w, std::max(wmin, lo[w]), std::min(wmax, hi[w]));
        column = {std::max(column[0], plane[0]), std::min(column[1], plane[1])};
      }
      for (int iw = column[0]; iw <= column[1]; ++iw) {
        std::array<int, 3> idx{};
        idx[static_cast<std::size_t>(u)] = iu;
        idx[static_cast<std::size_t>(v)] = iv;
        idx[static_cast<std::size_t>(w)] = iw;
        test(idx[0], idx[1], idx[2]);
      }
    }
  }
}

/// Occupies the free voxels not 6-connected to a free voxel of the grid boundary.
void fillClosed(OccupancyGrid& grid) {
  const int nx = grid.nx();
  const int ny = grid.ny();
  const int nz = grid.nz();
  std::vector<std::uint8_t> reached(grid.size(), 0);
  std::vector<std::size_t> stack;
  const auto seed = [&](int x, int y, int z) {
    const std::size_t i = grid.linearIndex(x, y, z);
    if (grid.at(i) == kFree && !reached[i]) {
      reached[i] = 1;
      stack.push_back(i);
    }
  };
  for (int z = 0; z < nz; ++z) {
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < nx; ++x) {
        if (x == 0 || y == 0 || z == 0 || x == nx - 1 || y == ny - 1 || z == nz - 1) {
          seed(x, y, z);
        }
      }
    }
  }
  while (!stack.empty()) {
    const Voxel c = grid.voxelOfIndex(stack.back());
    stack.pop_back();
    if (c.x > 0) seed(c.x - 1, c.y, c.z);
    if (c.x < nx - 1) seed(c.x + 1, c.y, c.z);
    if (c.y > 0) seed(c.x, c.y - 1, c.z);
    if (c.y < ny - 1) seed(c.x, c.y + 1, c.z);
    if (c.z > 0) seed(c.x, c.y, c.z - 1);
    if (c.z < nz - 1) seed(c.x, c.y, c.z + 1);
  }
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (!reached[i]) grid.set(i, kOccupied);
  }
}

}  // namespace

OccupancyGrid readMesh(const std::string& path, const MeshOptions& options, MeshStats* stats) {
  if (!std::isfinite(options.resolution_m) || !(options.resolution_m > 0.0)) {
    throwInputError("MeshOptions.resolution_m: must be positive and finite (required), got ",
                    options.resolution_m);
  }
  if (!std::isfinite(options.padding_m) || options.padding_m < 0.0) {
    throwInputError("MeshOptions.padding_m: must be >= 0 and finite, got ", options.padding_m);
  }
  if (options.crop_m) checkBox(*options.crop_m, "MeshOptions.crop_m");
  const std::string ext = lowerExtension(path);
  if (ext != ".dae" && ext != ".obj" && ext != ".stl") {
    fail(path, "unsupported extension '", ext, "' (expected .dae, .obj or .stl)");
  }

  if (ext == ".dae") {
    if (const auto bad = badColladaIndex(path)) {
      fail(path, "line ", bad->second, ": ", bad->first,
           ", not an index (COLLADA index lists hold unsigned integers)");
    }
  }
  Assimp::Importer importer;
  // The up axis is converted here (to z up), not by assimp (to y up); assimp still applies the
  // COLLADA unit to the root node.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    fail(path, "cannot read the mesh: ", importer.GetErrorString());
  }

  MeshStats found;
  Eigen::Matrix4d to_world = Eigen::Matrix4d::Identity();
  if (ext == ".dae") {
    const ColladaAsset asset = readColladaAsset(path);
    found.unit_scale = asset.unit_scale;
    found.up_axis = asset.up_axis;
    if (asset.up_axis == "Y_UP") {
      to_world.topLeftCorner<3, 3>() << 1, 0, 0, 0, 0, -1, 0, 1, 0;
    } else if (asset.up_axis == "X_UP") {
      to_world.topLeftCorner<3, 3>() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
    }
  }
  std::vector<Triangle> triangles;
  collectTriangles(*scene, *scene->mRootNode, to_world, triangles, found);
  found.triangles = triangles.size();
  if (triangles.empty()) {
    fail(path, "the mesh has no triangles (", found.lines_skipped, " lines, ", found.points_skipped,
         " points and ", found.triangles_non_finite,
         " triangles with a non-finite corner skipped)");
  }
  if (options.on_warning &&
      found.lines_skipped + found.points_skipped + found.triangles_non_finite > 0) {
    std::ostringstream note;
    note << "mesh '" << path << "': " << found.triangles << " triangles read; skipped "
         << found.lines_skipped << " lines, " << found.points_skipped << " points and "
         << found.triangles_non_finite
         << " triangles with a non-finite corner (only triangles occupy voxels)";
    options.on_warning(note.str());
  }

  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  std::vector<Triangle> kept;
  kept.reserve(triangles.size());
  for (const Triangle& t : triangles) {
    if (options.crop_m) {
      const Vec3 centre = 0.5 * (options.crop_m->lo + options.crop_m->hi);
      const Vec3 half = 0.5 * (options.crop_m->hi - options.crop_m->lo);
      if (!triangleOverlapsBox(t, centre, half)) {
        ++found.triangles_cropped;
        continue;
      }
    }
    for (const Vec3& p : t) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    kept.push_back(t);
  }
  if (kept.empty()) {
    const AlignedBox& c = *options.crop_m;
    fail(path, "no triangle touches MeshOptions.crop_m (lo (", c.lo.transpose(), ") hi (",
         c.hi.transpose(), ")); all ", found.triangles, " triangles were cropped");
  }
  if (options.crop_m) {
    lo = lo.cwiseMax(options.crop_m->lo);
    hi = hi.cwiseMin(options.crop_m->hi);
  }

  const double res = options.resolution_m;
  const Vec3 corner_m = lo - Vec3::Constant(options.padding_m);
  std::array<double, 3> n{};
  for (int a = 0; a < 3; ++a) {
    n[a] = std::floor((hi[a] + options.padding_m - corner_m[a]) / res) + 1.0;
  }
  if (n[0] * n[1] * n[2] > kMaxVoxels) {
    fail(path, "the grid would have ", n[0], " x ", n[1], " x ", n[2], " voxels at ", res,
         " m (limit 2^31); use a coarser resolution_m or a crop_m (mesh box lo (", lo.transpose(),
         ") hi (", hi.transpose(), "))");
  }
  if (n[0] * n[1] * n[2] > static_cast<double>(options.max_voxels)) {
    fail(path, "the grid would have ", n[0], " x ", n[1], " x ", n[2], " voxels at ", res,
         " m, more than the limit of ", options.max_voxels,
         " (MeshOptions::max_voxels, --max-voxels); use a coarser resolution_m or a crop_m (mesh "
         "box lo (",
         lo.transpose(), ") hi (", hi.transpose(), "))");
  }
  OccupancyGrid grid(static_cast<int>(n[0]), static_cast<int>(n[1]), static_cast<int>(n[2]), res,
                     corner_m);
  for (const Triangle& t : kept)
    voxeliseTriangle(t, grid);
  if (options.fill_closed) fillClosed(grid);
  if (stats) *stats = found;
  return grid;
}

}  // namespace voxroad
