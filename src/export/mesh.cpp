#include "voxroad/export/mesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <numeric>
#include <utility>

#include "output_file.hpp"
#include "voxroad/export/common.hpp"

namespace voxroad {
namespace {

// Two unit vectors spanning the plane orthogonal to unit vector n, with u x w = n.
std::pair<Eigen::Vector3d, Eigen::Vector3d> planeBasis(const Eigen::Vector3d& n) {
  Eigen::Index axis = 0;
  n.cwiseAbs().minCoeff(&axis);
  const Eigen::Vector3d u = n.cross(Eigen::Vector3d::Unit(axis)).normalized();
  return {u, n.cross(u)};
}

// Indices (into verts) of the vertices on the plane of row r, ordered counter-clockwise about
// the normal, collinear ones dropped. Fewer than three: no face.
std::vector<int> faceLoop(const HPolytope& p, int r, const std::vector<Eigen::Vector3d>& verts) {
  const Eigen::Vector3d n = p.A().row(r).transpose();
  std::vector<int> loop;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < verts.size(); ++i) {
    if (std::abs(n.dot(verts[i]) - p.b()[r]) <= kMeshPlaneToleranceM) {
      loop.push_back(static_cast<int>(i));
      centroid += verts[i];
    }
  }
  if (loop.size() < 3) return {};
  centroid /= static_cast<double>(loop.size());
  const auto [u, w] = planeBasis(n);
  std::vector<double> angle(verts.size(), 0.0);
  for (int i : loop) {
    const Eigen::Vector3d d = verts[static_cast<std::size_t>(i)] - centroid;
    angle[static_cast<std::size_t>(i)] = std::atan2(d.dot(w), d.dot(u));
  }
  std::sort(loop.begin(), loop.end(), [&angle](int a, int b) {
    return angle[static_cast<std::size_t>(a)] < angle[static_cast<std::size_t>(b)];
  });
  // Drop vertices within the tolerance of the line through their neighbours, until none is.
  bool dropped = true;
  while (dropped && loop.size() >= 3) {
    dropped = false;
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const Eigen::Vector3d& prev =
          verts[static_cast<std::size_t>(loop[(k + loop.size() - 1) % loop.size()])];
      const Eigen::Vector3d& cur = verts[static_cast<std::size_t>(loop[k])];
      const Eigen::Vector3d& next = verts[static_cast<std::size_t>(loop[(k + 1) % loop.size()])];
      const Eigen::Vector3d chord = next - prev;
      const double chord_m = chord.norm();
      const double offset_m = chord_m > 0.0 ? (cur - prev).cross(chord).norm() / chord_m : 0.0;
      if (offset_m <= kMeshPlaneToleranceM) {
        loop.erase(loop.begin() + static_cast<std::ptrdiff_t>(k));
        dropped = true;
        break;
      }
    }
  }
  if (loop.size() < 3) return {};
  return loop;
}

// True if row r describes the same half-space as an earlier row (to the mesh tolerance).
bool repeatsEarlierRow(const HPolytope& p, int r) {
  for (int q = 0; q < r; ++q) {
    if ((p.A().row(q) - p.A().row(r)).norm() <= kMeshPlaneToleranceM &&
        std::abs(p.b()[q] - p.b()[r]) <= kMeshPlaneToleranceM)
      return true;
  }
  return false;
}

void putLittleEndian(std::ostream& out, std::uint64_t bits, int bytes) {
  char buffer[8];
  for (int i = 0; i < bytes; ++i)
    buffer[i] = static_cast<char>((bits >> (8 * i)) & 0xFFU);
  out.write(buffer, bytes);
}

void putDouble(std::ostream& out, double value) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  putLittleEndian(out, bits, 8);
}

void putInt32(std::ostream& out, std::int32_t value) {
  putLittleEndian(out, static_cast<std::uint32_t>(value), 4);
}

std::vector<PolytopeMesh> regionMeshes(const Roadmap& roadmap) {
  std::vector<PolytopeMesh> meshes;
  meshes.reserve(roadmap.regions().size());
  for (const Region& region : roadmap.regions())
    meshes.push_back(polytopeMesh(region.polytope));
  return meshes;
}

}  // namespace

PolytopeMesh polytopeMesh(const HPolytope& polytope) {
  const std::vector<Eigen::Vector3d> verts = polytope.vertices();
  std::vector<std::array<int, 3>> triangles;
  for (int r = 0; r < polytope.rows(); ++r) {
    if (repeatsEarlierRow(polytope, r)) continue;
    const std::vector<int> loop = faceLoop(polytope, r, verts);
    for (std::size_t k = 1; k + 1 < loop.size(); ++k)
      triangles.push_back({loop[0], loop[k], loop[k + 1]});
  }
  // Keep only the vertices the triangles use, in their original (sorted) order.
  std::vector<int> remap(verts.size(), -1);
  for (const auto& t : triangles)
    for (int i : t)
      remap[static_cast<std::size_t>(i)] = 0;
  PolytopeMesh mesh;
  for (std::size_t i = 0; i < verts.size(); ++i) {
    if (remap[i] < 0) continue;
    remap[i] = static_cast<int>(mesh.vertices_m.size());
    mesh.vertices_m.push_back(verts[i]);
  }
  mesh.triangles.reserve(triangles.size());
  for (const auto& t : triangles) {
    mesh.triangles.push_back({remap[static_cast<std::size_t>(t[0])],
                              remap[static_cast<std::size_t>(t[1])],
                              remap[static_cast<std::size_t>(t[2])]});
  }
  return mesh;
}

void writePly(const Roadmap& roadmap, const std::string& path, const PlyOptions& options) {
  const std::vector<PolytopeMesh> meshes = regionMeshes(roadmap);
  std::size_t vertex_count = 0, triangle_count = 0;
  for (const PolytopeMesh& m : meshes) {
    vertex_count += m.vertices_m.size();
    triangle_count += m.triangles.size();
  }
  detail::OutputFile file(path, options.binary);
  std::ostream& out = file.stream();
  out << "ply\nformat " << (options.binary ? "binary_little_endian" : "ascii") << " 1.0\n"
      << "comment voxroad roadmap: " << meshes.size()
      << " regions, one closed triangle mesh each, world metres\n"
      << "element vertex " << vertex_count << "\n"
      << "property double x\nproperty double y\nproperty double z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "property int region\n"
      << "element face " << triangle_count << "\n"
      << "property list uchar int vertex_indices\nend_header\n";
  for (std::size_t r = 0; r < meshes.size(); ++r) {
    const Rgb c = regionColour(static_cast<int>(r));
    for (const Eigen::Vector3d& v : meshes[r].vertices_m) {
      if (options.binary) {
        putDouble(out, v.x());
        putDouble(out, v.y());
        putDouble(out, v.z());
        out.put(static_cast<char>(c.r)).put(static_cast<char>(c.g)).put(static_cast<char>(c.b));
        putInt32(out, static_cast<std::int32_t>(r));
      } else {
        out << formatNumber(v.x()) << ' ' << formatNumber(v.y()) << ' ' << formatNumber(v.z())
            << ' ' << int{c.r} << ' ' << int{c.g} << ' ' << int{c.b} << ' ' << r << '\n';
      }
    }
  }
  std::size_t first = 0;
  for (const PolytopeMesh& m : meshes) {
    for (const auto& t : m.triangles) {
      if (options.binary) {
        out.put(3);
        for (int i : t)
          putInt32(out, static_cast<std::int32_t>(first + static_cast<std::size_t>(i)));
      } else {
        out << '3';
        for (int i : t)
          out << ' ' << first + static_cast<std::size_t>(i);
        out << '\n';
      }
    }
    first += m.vertices_m.size();
  }
  file.close();
}

std::string objMaterialPath(const std::string& obj_path) {
  return std::filesystem::path(obj_path).replace_extension(".mtl").string();
}

void writeObj(const Roadmap& roadmap, const std::string& path, const ObjOptions& options) {
  const std::vector<PolytopeMesh> meshes = regionMeshes(roadmap);
  const std::size_t n = meshes.size();
  const std::string mtl_path = objMaterialPath(path);
  detail::OutputFile file(path);
  std::ostream& out = file.stream();
  out << "# voxroad roadmap: " << n << " regions, one closed triangle mesh each, world metres\n";
  if (options.write_mtl)
    out << "mtllib " << std::filesystem::path(mtl_path).filename().string() << '\n';
  std::size_t first = 1;
  for (std::size_t r = 0; r < n; ++r) {
    const std::string name = regionName(r, n);
    out << "o " << name << '\n';
    if (options.write_mtl) out << "usemtl " << name << '\n';
    for (const Eigen::Vector3d& v : meshes[r].vertices_m)
      out << "v " << formatNumber(v.x()) << ' ' << formatNumber(v.y()) << ' ' << formatNumber(v.z())
          << '\n';
    for (const auto& t : meshes[r].triangles) {
      out << 'f';
      for (int i : t)
        out << ' ' << first + static_cast<std::size_t>(i);
      out << '\n';
    }
    first += meshes[r].vertices_m.size();
  }
  file.close();
  if (!options.write_mtl) return;
  detail::OutputFile mtl(mtl_path);
  mtl.stream() << "# voxroad region colours (regionColour), one material per region\n";
  for (std::size_t r = 0; r < n; ++r) {
    const Rgb c = regionColour(static_cast<int>(r));
    mtl.stream() << "newmtl " << regionName(r, n) << "\nKa 0.0 0.0 0.0\nKd "
                 << formatNumber(c.r / 255.0) << ' ' << formatNumber(c.g / 255.0) << ' '
                 << formatNumber(c.b / 255.0) << "\nd 1.0\nillum 1\n";
  }
  mtl.close();
}

}  // namespace voxroad
