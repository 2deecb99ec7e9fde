// PLY and OBJ export: counts, every triangle in a facet of its own polytope, outward winding,
// one closed mesh per region (each edge used once in each direction), colours and materials.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "export/export_test_util.hpp"
#include "test_util.hpp"
#include "voxroad/export/common.hpp"
#include "voxroad/export/mesh.hpp"

namespace voxroad {
namespace {

constexpr double kTolM = 1e-9;

// A mesh as read back from a file, each vertex tagged with its region.
struct FileMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<int> vertex_region;
  std::vector<Rgb> vertex_colour;
  std::vector<std::array<int, 3>> triangles;
};

const std::vector<std::string> kPlyProperties = {
    "property double x",    "property double y",
    "property double z",    "property uchar red",
    "property uchar green", "property uchar blue",
    "property int region",  "property list uchar int vertex_indices"};

FileMesh readPly(const std::string& path) {
  const std::string data = test::readBytes(path);
  FileMesh mesh;
  const std::size_t header_end = data.find("end_header\n");
  EXPECT_NE(header_end, std::string::npos);
  if (header_end == std::string::npos) return mesh;
  std::size_t vertices = 0, faces = 0;
  bool binary = false;
  std::vector<std::string> properties;
  for (const std::string& line : test::splitLines(data.substr(0, header_end))) {
    if (line.rfind("format ", 0) == 0) {
      binary = line == "format binary_little_endian 1.0";
      if (!binary) {
        EXPECT_EQ(line, "format ascii 1.0");
      }
    } else if (line.rfind("element vertex ", 0) == 0) {
      vertices = std::stoul(line.substr(15));
    } else if (line.rfind("element face ", 0) == 0) {
      faces = std::stoul(line.substr(13));
    } else if (line.rfind("property ", 0) == 0) {
      properties.push_back(line);
    }
  }
  EXPECT_EQ(properties, kPlyProperties);
  const std::size_t body = header_end + std::strlen("end_header\n");
  if (binary) {
    const std::size_t expected = body + vertices * (3 * 8 + 3 + 4) + faces * (1 + 3 * 4);
    EXPECT_EQ(data.size(), expected);
    if (data.size() != expected) return mesh;
    std::size_t at = body;
    const auto take = [&data, &at](void* dst, std::size_t bytes) {
      std::memcpy(dst, data.data() + at, bytes);  // the test host is little endian
      at += bytes;
    };
    for (std::size_t i = 0; i < vertices; ++i) {
      Eigen::Vector3d v;
      for (int c = 0; c < 3; ++c)
        take(&v[c], 8);
      Rgb colour;
      take(&colour.r, 1), take(&colour.g, 1), take(&colour.b, 1);
      std::int32_t region = 0;
      take(&region, 4);
      mesh.vertices.push_back(v);
      mesh.vertex_colour.push_back(colour);
      mesh.vertex_region.push_back(region);
    }
    for (std::size_t i = 0; i < faces; ++i) {
      std::uint8_t count = 0;
      take(&count, 1);
      EXPECT_EQ(count, 3);
      std::array<std::int32_t, 3> t{};
      for (auto& index : t)
        take(&index, 4);
      mesh.triangles.push_back({t[0], t[1], t[2]});
    }
  } else {
    std::istringstream in(data.substr(body));
    for (std::size_t i = 0; i < vertices; ++i) {
      Eigen::Vector3d v;
      int r = 0, g = 0, b = 0, region = 0;
      in >> v.x() >> v.y() >> v.z() >> r >> g >> b >> region;
      mesh.vertices.push_back(v);
      mesh.vertex_colour.push_back({static_cast<std::uint8_t>(r), static_cast<std::uint8_t>(g),
                                    static_cast<std::uint8_t>(b)});
      mesh.vertex_region.push_back(region);
    }
    for (std::size_t i = 0; i < faces; ++i) {
      int count = 0;
      std::array<int, 3> t{};
      in >> count >> t[0] >> t[1] >> t[2];
      EXPECT_EQ(count, 3);
      mesh.triangles.push_back(t);
    }
    EXPECT_TRUE(static_cast<bool>(in));
    std::string rest;
    in >> rest;
    EXPECT_TRUE(rest.empty()) << "trailing data: " << rest;
  }
  return mesh;
}

FileMesh readObj(const std::string& path, std::vector<std::string>* materials) {
  FileMesh mesh;
  int region = -1;
  for (const std::string& line : test::splitLines(test::readBytes(path))) {
    std::istringstream in(line);
    std::string tag;
    in >> tag;
    if (tag == "o") {
      std::string name;
      in >> name;
      region = std::stoi(name.substr(7));
    } else if (tag == "usemtl") {
      std::string name;
      in >> name;
      materials->push_back(name);
    } else if (tag == "v") {
      Eigen::Vector3d v;
      in >> v.x() >> v.y() >> v.z();
      EXPECT_TRUE(static_cast<bool>(in)) << line;
      mesh.vertices.push_back(v);
      mesh.vertex_region.push_back(region);
    } else if (tag == "f") {
      std::array<int, 3> t{};
      in >> t[0] >> t[1] >> t[2];
      EXPECT_TRUE(static_cast<bool>(in)) << line;
      for (int& i : t)
        --i;
      mesh.triangles.push_back(t);
    }
  }
  return mesh;
}

// Checks a read-back mesh against the roadmap's polytopes.
void expectRegionMeshes(const Roadmap& rm, const FileMesh& mesh) {
  const std::size_t n = rm.regions().size();
  std::vector<std::size_t> vertices_of(n, 0), triangles_of(n, 0);
  std::size_t expected_vertices = 0;
  for (const Region& r : rm.regions())
    expected_vertices += r.polytope.vertices().size();
  EXPECT_EQ(mesh.vertices.size(), expected_vertices);  // every polytope vertex, once per region
  for (int region : mesh.vertex_region) {
    ASSERT_GE(region, 0);
    ASSERT_LT(static_cast<std::size_t>(region), n);
    ++vertices_of[static_cast<std::size_t>(region)];
  }
  std::vector<std::map<std::pair<int, int>, int>> directed(n);
  for (const auto& t : mesh.triangles) {
    for (int i : t) {
      ASSERT_GE(i, 0);
      ASSERT_LT(static_cast<std::size_t>(i), mesh.vertices.size());
    }
    const int region = mesh.vertex_region[static_cast<std::size_t>(t[0])];
    EXPECT_EQ(mesh.vertex_region[static_cast<std::size_t>(t[1])], region);
    EXPECT_EQ(mesh.vertex_region[static_cast<std::size_t>(t[2])], region);
    const Region& reg = rm.regions()[static_cast<std::size_t>(region)];
    const HPolytope& p = reg.polytope;
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = mesh.vertices[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = mesh.vertices[static_cast<std::size_t>(t[2])];
    // Inside the polytope, and all three on one common row plane (the triangle is in a facet).
    bool on_common_plane = false;
    for (int r = 0; r < p.rows(); ++r) {
      const auto off = [&](const Eigen::Vector3d& v) {
        return std::abs(p.A().row(r).dot(v) - p.b()[r]);
      };
      on_common_plane = on_common_plane || (off(a) <= kTolM && off(b) <= kTolM && off(c) <= kTolM);
    }
    EXPECT_TRUE(on_common_plane) << "triangle of region " << region << " not in a facet";
    for (const Eigen::Vector3d* v : {&a, &b, &c})
      EXPECT_TRUE(p.contains(*v, kTolM));
    // Outward winding, positive area.
    const Eigen::Vector3d normal = (b - a).cross(c - a);
    EXPECT_GT(normal.norm(), 1e-12) << "degenerate triangle in region " << region;
    EXPECT_GT(normal.dot((a + b + c) / 3.0 - reg.interior_point_m), 0.0)
        << "inward triangle in region " << region;
    ++triangles_of[static_cast<std::size_t>(region)];
    auto& edges = directed[static_cast<std::size_t>(region)];
    ++edges[{t[0], t[1]}], ++edges[{t[1], t[2]}], ++edges[{t[2], t[0]}];
  }
  for (std::size_t r = 0; r < n; ++r) {
    EXPECT_EQ(vertices_of[r], rm.regions()[r].polytope.vertices().size()) << "region " << r;
    // A closed triangulated sphere: F = 2 V - 4.
    EXPECT_EQ(triangles_of[r], 2 * vertices_of[r] - 4) << "region " << r;
    for (const auto& [edge, count] : directed[r]) {
      EXPECT_EQ(count, 1) << "region " << r << " edge used twice in one direction";
      const auto opposite = directed[r].find({edge.second, edge.first});
      EXPECT_TRUE(opposite != directed[r].end() && opposite->second == 1)
          << "region " << r << ": open edge " << edge.first << "-" << edge.second;
    }
  }
}

TEST(MeshExport, PolytopeMeshOfABoxIsTwelveOutwardTriangles) {
  const HPolytope box = HPolytope::fromBox({Eigen::Vector3d(-1, 0, 2), Eigen::Vector3d(1, 3, 2.5)});
  const PolytopeMesh mesh = polytopeMesh(box);
  EXPECT_EQ(mesh.vertices_m.size(), 8U);
  ASSERT_EQ(mesh.triangles.size(), 12U);
  const Eigen::Vector3d centre(0, 1.5, 2.25);
  double area = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d n = (mesh.vertices_m[static_cast<std::size_t>(t[1])] -
                               mesh.vertices_m[static_cast<std::size_t>(t[0])])
                                  .cross(mesh.vertices_m[static_cast<std::size_t>(t[2])] -
                                         mesh.vertices_m[static_cast<std::size_t>(t[0])]);
    EXPECT_GT(n.dot(mesh.vertices_m[static_cast<std::size_t>(t[0])] - centre), 0.0);
    area += 0.5 * n.norm();
  }
  EXPECT_NEAR(area, 2 * (2 * 3 + 2 * 0.5 + 3 * 0.5), 1e-12);
}

TEST(MeshExport, BinaryPlyIsOneClosedOutwardMeshPerRegion) {
  const Roadmap& rm = test::smallExportRoadmap();
  ASSERT_GE(rm.regions().size(), 3U);
  const std::string path = (test::tempDir() / "regions.ply").string();
  writePly(rm, path);
  const FileMesh mesh = readPly(path);
  expectRegionMeshes(rm, mesh);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Rgb want = regionColour(mesh.vertex_region[i]);
    EXPECT_EQ(mesh.vertex_colour[i].r, want.r);
    EXPECT_EQ(mesh.vertex_colour[i].g, want.g);
    EXPECT_EQ(mesh.vertex_colour[i].b, want.b);
  }
}

TEST(MeshExport, AsciiPlyMatchesBinaryPly) {
  const Roadmap& rm = test::smallExportRoadmap();
  const auto dir = test::tempDir();
  writePly(rm, (dir / "b.ply").string());
  PlyOptions ascii;
  ascii.binary = false;
  writePly(rm, (dir / "a.ply").string(), ascii);
  const FileMesh a = readPly((dir / "a.ply").string());
  const FileMesh b = readPly((dir / "b.ply").string());
  expectRegionMeshes(rm, a);
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  for (std::size_t i = 0; i < a.vertices.size(); ++i)
    EXPECT_EQ(a.vertices[i], b.vertices[i]);
  EXPECT_EQ(a.vertex_region, b.vertex_region);
  EXPECT_EQ(a.triangles, b.triangles);
}

// Regions with slanted rows, a three-plane corner cut, a four-plane apex and 4-valent vertices
// far from the origin (the built test map's regions are mostly boxes).
Roadmap slantedRoadmap() {
  std::vector<Region> regions;
  HPolytope cut = HPolytope::fromBox({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 2, 2)});
  cut.addHalfspace(Eigen::Vector3d(1, 1, 0), 3.5);
  cut.addHalfspace(Eigen::Vector3d(1, 0, -1), 1.5);
  cut.addHalfspace(Eigen::Vector3d(1, 1, 1), 5.0);
  HPolytope pyramid;
  for (const Eigen::Vector3d& n : {Eigen::Vector3d(1, 0, 0.5), Eigen::Vector3d(-1, 0, 0.5),
                                   Eigen::Vector3d(0, 1, 0.5), Eigen::Vector3d(0, -1, 0.5)})
    pyramid.addHalfspace(n, n.dot(Eigen::Vector3d(5, 0, 2)));  // apex (5, 0, 2)
  pyramid.addHalfspace(Eigen::Vector3d(0, 0, -1), 0.0);
  HPolytope octahedron;
  const Eigen::Vector3d centre(1000.25, -2000.5, 300.125);
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d n(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1);
    octahedron.addHalfspace(n, n.dot(centre) + 0.75);
  }
  for (const HPolytope& p : {cut, pyramid, octahedron}) {
    Region r;
    r.polytope = p.removeRedundant();
    r.interior_point_m = r.polytope.chebyshevCentre().centre;
    regions.push_back(r);
  }
  return test::assembleRoadmap(OccupancyGrid(1, 1, 2, 1.0), std::move(regions));
}

TEST(MeshExport, SlantedPolytopesGiveClosedOutwardMeshes) {
  const Roadmap rm = slantedRoadmap();
  EXPECT_EQ(polytopeMesh(rm.regions()[1].polytope).vertices_m.size(), 5U);
  EXPECT_EQ(polytopeMesh(rm.regions()[2].polytope).vertices_m.size(), 6U);
  const auto dir = test::tempDir();
  writePly(rm, (dir / "slanted.ply").string());
  expectRegionMeshes(rm, readPly((dir / "slanted.ply").string()));
  writeObj(rm, (dir / "slanted.obj").string());
  std::vector<std::string> used;
  expectRegionMeshes(rm, readObj((dir / "slanted.obj").string(), &used));
}

TEST(MeshExport, ObjHasOneObjectAndMaterialPerRegion) {
  const Roadmap& rm = test::smallExportRoadmap();
  const auto dir = test::tempDir();
  const std::string path = (dir / "regions.obj").string();
  writeObj(rm, path);
  std::vector<std::string> used;
  const FileMesh mesh = readObj(path, &used);
  expectRegionMeshes(rm, mesh);
  ASSERT_EQ(used.size(), rm.regions().size());
  for (std::size_t r = 0; r < used.size(); ++r)
    EXPECT_EQ(used[r], regionName(r, rm.regions().size()));

  EXPECT_EQ(objMaterialPath(path), (dir / "regions.mtl").string());
  EXPECT_NE(test::readBytes(path).find("mtllib regions.mtl\n"), std::string::npos);
  std::map<std::string, std::array<double, 3>> kd;
  std::string current;
  for (const std::string& line : test::splitLines(test::readBytes(objMaterialPath(path)))) {
    std::istringstream in(line);
    std::string tag;
    in >> tag;
    if (tag == "newmtl") in >> current;
    if (tag == "Kd") in >> kd[current][0] >> kd[current][1] >> kd[current][2];
  }
  ASSERT_EQ(kd.size(), rm.regions().size());
  for (std::size_t r = 0; r < rm.regions().size(); ++r) {
    const Rgb c = regionColour(static_cast<int>(r));
    const auto& got = kd.at(regionName(r, rm.regions().size()));
    EXPECT_NEAR(got[0], c.r / 255.0, 1e-12);
    EXPECT_NEAR(got[1], c.g / 255.0, 1e-12);
    EXPECT_NEAR(got[2], c.b / 255.0, 1e-12);
  }
}

TEST(MeshExport, ObjWithoutMaterialsWritesNoMtl) {
  const auto dir = test::tempDir();
  ObjOptions options;
  options.write_mtl = false;
  writeObj(test::smallExportRoadmap(), (dir / "plain.obj").string(), options);
  EXPECT_FALSE(std::filesystem::exists(dir / "plain.mtl"));
  EXPECT_EQ(test::readBytes((dir / "plain.obj").string()).find("mtllib"), std::string::npos);
}

TEST(MeshExport, PaletteIsDeterministicAndNeighboursDiffer) {
  for (int r = 0; r < 200; ++r) {
    const Rgb a = regionColour(r), b = regionColour(r), next = regionColour(r + 1);
    EXPECT_TRUE(a.r == b.r && a.g == b.g && a.b == b.b);
    const int diff = std::abs(a.r - next.r) + std::abs(a.g - next.g) + std::abs(a.b - next.b);
    EXPECT_GT(diff, 60) << "regions " << r << " and " << r + 1 << " look alike";
  }
  EXPECT_EQ(hexColour({255, 0, 16}), "#ff0010");
}

TEST(MeshExport, UnwritablePathsThrowNamingThePath) {
  const auto dir = test::tempDir();
  const std::string bad_ply = (dir / "missing" / "x.ply").string();
  try {
    writePly(test::smallExportRoadmap(), bad_ply);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(bad_ply), std::string::npos) << e.what();
  }
  const std::string bad_obj = (dir / "missing" / "x.obj").string();
  EXPECT_THROW(writeObj(test::smallExportRoadmap(), bad_obj), InputError);
  // The material library cannot be created: a directory is in its way.
  std::filesystem::create_directory(dir / "blocked.mtl");
  try {
    writeObj(test::smallExportRoadmap(), (dir / "blocked.obj").string());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "blocked.mtl").string()), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace voxroad
