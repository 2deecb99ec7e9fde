// Drake export: the YAML is a name -> {ambient_dimension, A, b} mapping equal to the polytopes,
// names zero padded in region order; the edges JSON lists every edge in both directions.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <tuple>

#include "export/export_test_util.hpp"
#include "test_util.hpp"
#include "voxroad/export/common.hpp"
#include "voxroad/export/drake.hpp"

namespace voxroad {
namespace {

struct YamlPolytope {
  int ambient_dimension = -1;
  std::vector<std::vector<double>> A;
  std::vector<double> b;
};

struct YamlRegions {
  std::vector<std::string> names;  // in file order
  std::map<std::string, YamlPolytope> regions;
};

// "[1.0, -2.5e-03, 3.0]" -> numbers; fails the test on anything else.
std::vector<double> parseFlowList(const std::string& text) {
  std::vector<double> out;
  const std::size_t open = text.find('['), close = text.rfind(']');
  EXPECT_NE(open, std::string::npos) << text;
  EXPECT_NE(close, std::string::npos) << text;
  if (open == std::string::npos || close == std::string::npos) return out;
  std::stringstream items(text.substr(open + 1, close - open - 1));
  for (std::string item; std::getline(items, item, ',');) {
    char* end = nullptr;
    out.push_back(std::strtod(item.c_str(), &end));
    EXPECT_TRUE(end != item.c_str()) << "not a number: '" << item << "'";
  }
  return out;
}

// A parser for exactly the block layout the writer documents: a top-level key per region, then
// "  ambient_dimension: N", "  A:" with "    - [..]" rows, and "  b: [..]".
YamlRegions parseDrakeYaml(const std::string& text) {
  YamlRegions out;
  YamlPolytope* current = nullptr;
  bool in_a = false;
  for (const std::string& line : test::splitLines(text)) {
    if (line.empty() || line[0] == '#') continue;
    if (line == "{}") continue;
    if (line[0] != ' ') {
      EXPECT_EQ(line.back(), ':') << line;
      const std::string name = line.substr(0, line.size() - 1);
      EXPECT_EQ(out.regions.count(name), 0U) << "duplicate key " << name;
      out.names.push_back(name);
      current = &out.regions[name];
      in_a = false;
      continue;
    }
    EXPECT_NE(current, nullptr) << "value outside a region: " << line;
    if (current == nullptr) continue;
    if (line.rfind("  ambient_dimension: ", 0) == 0) {
      current->ambient_dimension = std::atoi(line.c_str() + 21);
      in_a = false;
    } else if (line == "  A:") {
      in_a = true;
    } else if (line.rfind("    - ", 0) == 0) {
      EXPECT_TRUE(in_a) << line;
      current->A.push_back(parseFlowList(line));
    } else if (line.rfind("  b: ", 0) == 0) {
      current->b = parseFlowList(line);
      in_a = false;
    } else {
      ADD_FAILURE() << "unexpected line: " << line;
    }
  }
  return out;
}

TEST(DrakeExport, YamlHoldsEveryPolytopeWithOrderedPaddedNames) {
  const Roadmap& rm = test::smallExportRoadmap();
  ASSERT_GE(rm.regions().size(), 3U);
  const std::string path = (test::tempDir() / "regions.yaml").string();
  writeDrake(rm, path);
  const YamlRegions yaml = parseDrakeYaml(test::readBytes(path));

  ASSERT_EQ(yaml.names.size(), rm.regions().size());
  const std::regex padded("region_[0-9]{5}");
  for (std::size_t i = 0; i < yaml.names.size(); ++i) {
    EXPECT_TRUE(std::regex_match(yaml.names[i], padded)) << yaml.names[i];
    EXPECT_EQ(std::stoul(yaml.names[i].substr(7)), i);
    if (i > 0) {
      EXPECT_LT(yaml.names[i - 1], yaml.names[i]);  // string order = region order
    }
  }
  for (std::size_t i = 0; i < rm.regions().size(); ++i) {
    const HPolytope& p = rm.regions()[i].polytope;
    const YamlPolytope& y = yaml.regions.at(yaml.names[i]);
    EXPECT_EQ(y.ambient_dimension, 3);
    ASSERT_EQ(y.A.size(), y.b.size()) << yaml.names[i];
    ASSERT_EQ(static_cast<int>(y.b.size()), p.rows()) << yaml.names[i];
    for (int r = 0; r < p.rows(); ++r) {
      ASSERT_EQ(y.A[static_cast<std::size_t>(r)].size(), 3U);
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(y.A[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)], p.A()(r, c),
                    1e-12);
      EXPECT_NEAR(y.b[static_cast<std::size_t>(r)], p.b()[r], 1e-12);
    }
  }
}

// A 2D roadmap (one layer) is written as 2D polygons: its prisms' vertical rows in x and y, the
// same set as the prism at the layer's height; the edges file says so and has 2D witnesses.
TEST(DrakeExport, A2DRoadmapGivesPolygons) {
  OccupancyGrid plan(14, 11, 1, 0.2, Vec3(-1.0, 3.0, 0.0));
  plan.markPlanar();
  for (int y = 3; y < 8; ++y)
    plan.set({6, y, 0}, kOccupied);
  for (int k = 0; k < 5; ++k)
    plan.set({9 + k, 2 + k, 0}, kOccupied);
  const Roadmap rm = buildRoadmap(plan, RoadmapOptions{});
  ASSERT_TRUE(rm.isPlanar());
  ASSERT_GE(rm.regions().size(), 3U);
  const std::string path = (test::tempDir() / "plan2d.yaml").string();
  const std::string edges = (test::tempDir() / "plan2d.edges.json").string();
  DrakeOptions options;
  options.edges_path = edges;
  writeDrake(rm, path, options);
  const YamlRegions yaml = parseDrakeYaml(test::readBytes(path));
  ASSERT_EQ(yaml.names.size(), rm.regions().size());
  const double z = rm.frame().planeZM();
  for (std::size_t i = 0; i < rm.regions().size(); ++i) {
    const YamlPolytope& y = yaml.regions.at(yaml.names[i]);
    EXPECT_EQ(y.ambient_dimension, 2);
    ASSERT_EQ(y.A.size(), y.b.size());
    ASSERT_GE(y.A.size(), 3U) << "a bounded polygon";
    for (const std::vector<double>& row : y.A)
      ASSERT_EQ(row.size(), 2U);
    // Same set: a lattice finer than the cells, in and around the map, classified alike.
    const HPolytope& p = rm.regions()[i].polytope;
    for (double px = -1.1; px < 1.9; px += 0.0371) {
      for (double py = 2.9; py < 5.3; py += 0.0413) {
        bool inside = true;
        for (std::size_t r = 0; r < y.A.size(); ++r)
          inside = inside && y.A[r][0] * px + y.A[r][1] * py <= y.b[r] + kGeometryTolerance;
        EXPECT_EQ(inside, p.contains(Vec3(px, py, z)))
            << yaml.names[i] << " at " << px << ", " << py;
      }
    }
  }
  const std::string json = test::readBytes(edges);
  EXPECT_NE(json.find("\"ambient_dimension\": 2,"), std::string::npos);
  EXPECT_TRUE(std::regex_search(json, std::regex("\"witness_m\": \\[[^,\\]]+, [^,\\]]+\\],")));
  EXPECT_FALSE(std::regex_search(json, std::regex("\"witness_m\": \\[[^\\]]*,[^\\]]*,")));
}

TEST(DrakeExport, NumbersRoundTripExactly) {
  HPolytope::Matrix A(2, 3);
  A << 0.1, 0.2, 0.3, -1.0 / 3.0, 1e-7, 2.0;
  Eigen::VectorXd b(2);
  b << 1.0 / 3.0, -123456.789012345678;
  std::vector<Region> regions(1);
  regions[0].polytope = HPolytope(A, b);
  const Roadmap rm = test::assembleRoadmap(OccupancyGrid(1, 1, 2, 1.0), std::move(regions));
  const std::string path = (test::tempDir() / "one.yaml").string();
  writeDrake(rm, path);
  const YamlRegions yaml = parseDrakeYaml(test::readBytes(path));
  ASSERT_EQ(yaml.names, std::vector<std::string>{"region_00000"});
  const YamlPolytope& y = yaml.regions.at("region_00000");
  const HPolytope& p = rm.regions()[0].polytope;
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(y.A[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)], p.A()(r, c));
    EXPECT_EQ(y.b[static_cast<std::size_t>(r)], p.b()[r]);
  }
}

TEST(DrakeExport, EmptyRoadmapIsAnEmptyMapping) {
  const std::string path = (test::tempDir() / "empty.yaml").string();
  const Roadmap empty = test::assembleRoadmap(OccupancyGrid(1, 1, 1, 1.0));
  writeDrake(empty, path);
  const std::string text = test::readBytes(path);
  EXPECT_NE(text.find("\n{}\n"), std::string::npos) << text;
  EXPECT_TRUE(parseDrakeYaml(text).names.empty());
}

TEST(DrakeExport, EdgesJsonListsBothDirections) {
  const Roadmap& rm = test::smallExportRoadmap();
  const std::size_t edge_count = boost::num_edges(rm.graph());
  ASSERT_GT(edge_count, 0U);
  const auto dir = test::tempDir();
  DrakeOptions options;
  options.edges_path = (dir / "edges.json").string();
  writeDrake(rm, (dir / "regions.yaml").string(), options);
  const std::string text = test::readBytes(options.edges_path);
  ASSERT_FALSE(text.empty());
  EXPECT_NE(text.find("\"region_count\": " + std::to_string(rm.regions().size())),
            std::string::npos);

  const std::regex entry(
      "\\{\"from\": \"(region_[0-9]+)\", \"to\": \"(region_[0-9]+)\", \"from_index\": ([0-9]+), "
      "\"to_index\": ([0-9]+), \"witness_m\": \\[([^\\]]*)\\], \"overlap_radius_m\": ([^,]+), "
      "\"length_m\": ([^}]+)\\}");
  std::map<std::pair<std::size_t, std::size_t>, std::vector<double>> parsed;
  std::size_t entries = 0;
  std::pair<std::size_t, std::size_t> previous{0, 0};
  for (auto it = std::sregex_iterator(text.begin(), text.end(), entry);
       it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    const std::size_t from = std::stoul(m[3]), to = std::stoul(m[4]);
    EXPECT_EQ(m[1].str(),
              "region_" + std::string(5 - std::to_string(from).size(), '0') + std::to_string(from));
    EXPECT_EQ(std::stoul(m[2].str().substr(7)), to);
    if (entries > 0) {
      EXPECT_LT(previous, std::make_pair(from, to));  // sorted, no repeats
    }
    previous = {from, to};
    std::vector<double> values = parseFlowList("[" + m[5].str() + "]");
    values.push_back(std::stod(m[6]));
    values.push_back(std::stod(m[7]));
    parsed[{from, to}] = values;
    ++entries;
  }
  EXPECT_EQ(entries, 2 * edge_count);
  for (auto [it, end] = boost::edges(rm.graph()); it != end; ++it) {
    const auto u = static_cast<std::size_t>(boost::source(*it, rm.graph()));
    const auto v = static_cast<std::size_t>(boost::target(*it, rm.graph()));
    const RegionEdge& e = rm.graph()[*it];
    for (const auto& key : {std::make_pair(u, v), std::make_pair(v, u)}) {
      ASSERT_EQ(parsed.count(key), 1U) << key.first << " -> " << key.second;
      const std::vector<double>& got = parsed.at(key);
      ASSERT_EQ(got.size(), 5U);
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(got[static_cast<std::size_t>(c)], e.witness_m[c]);
      EXPECT_EQ(got[3], e.overlap_radius_m);
      EXPECT_EQ(got[4], e.length_m);
    }
  }
}

// A subset (a corridor's regions): only those regions, under their roadmap names, and only the
// edges among them, indexed by position in the subset.
TEST(DrakeExport, SubsetWritesItsRegionsAndTheEdgesAmongThem) {
  const Roadmap& rm = test::smallExportRoadmap();
  const std::size_t n = rm.regions().size();
  ASSERT_GE(n, 4U);
  std::vector<int> subset;
  for (std::size_t i = 0; i < n; i += 2)
    subset.push_back(static_cast<int>(i));
  const auto dir = test::tempDir();
  DrakeOptions options;
  options.edges_path = (dir / "subset.edges.json").string();
  options.regions = subset;
  const std::string path = (dir / "subset.yaml").string();
  writeDrake(rm, path, options);
  const YamlRegions yaml = parseDrakeYaml(test::readBytes(path));
  ASSERT_EQ(yaml.names.size(), subset.size());
  for (std::size_t k = 0; k < subset.size(); ++k) {
    EXPECT_EQ(yaml.names[k], regionName(static_cast<std::size_t>(subset[k]), n));
    EXPECT_EQ(yaml.regions.at(yaml.names[k]).b.size(),
              static_cast<std::size_t>(
                  rm.regions()[static_cast<std::size_t>(subset[k])].polytope.rows()));
  }
  std::set<std::pair<std::size_t, std::size_t>> expected;
  for (const RegionEdgeRecord& e : rm.edges()) {
    const auto u = std::find(subset.begin(), subset.end(), static_cast<int>(e.u));
    const auto v = std::find(subset.begin(), subset.end(), static_cast<int>(e.v));
    if (u == subset.end() || v == subset.end()) continue;
    const auto pu = static_cast<std::size_t>(u - subset.begin());
    const auto pv = static_cast<std::size_t>(v - subset.begin());
    expected.insert({pu, pv});
    expected.insert({pv, pu});
  }
  const std::string text = test::readBytes(options.edges_path);
  EXPECT_NE(text.find("\"region_count\": " + std::to_string(subset.size()) +
                      ",\n  \"roadmap_region_count\": " + std::to_string(n)),
            std::string::npos)
      << text;
  const std::regex entry(
      "\"from\": \"region_([0-9]+)\", \"to\": \"region_([0-9]+)\", \"from_index\": ([0-9]+), "
      "\"to_index\": ([0-9]+)");
  std::set<std::pair<std::size_t, std::size_t>> got;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), entry);
       it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    const std::size_t from = std::stoul(m[3]), to = std::stoul(m[4]);
    ASSERT_LT(from, subset.size());
    ASSERT_LT(to, subset.size());
    EXPECT_EQ(std::stoi(m[1]), subset[from]);
    EXPECT_EQ(std::stoi(m[2]), subset[to]);
    got.insert({from, to});
  }
  EXPECT_EQ(got, expected);
  EXPECT_FALSE(expected.empty());

  options.regions = std::vector<int>{2, 1};
  test::expectInputErrorWith([&] { writeDrake(rm, path, options); },
                             "DrakeOptions.regions: must be ascending without repeats, got 1 "
                             "after 2");
  options.regions = std::vector<int>{static_cast<int>(n)};
  test::expectInputErrorWith(
      [&] { writeDrake(rm, path, options); },
      "DrakeOptions.regions: region " + std::to_string(n) + " is not in the roadmap");
}

TEST(DrakeExport, UnwritablePathsThrowNamingThePath) {
  const auto dir = test::tempDir();
  const std::string bad = (dir / "no_such_dir" / "regions.yaml").string();
  try {
    writeDrake(test::smallExportRoadmap(), bad);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
  DrakeOptions options;
  options.edges_path = (dir / "no_such_dir" / "edges.json").string();
  try {
    writeDrake(test::smallExportRoadmap(), (dir / "ok.yaml").string(), options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(options.edges_path), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace voxroad
