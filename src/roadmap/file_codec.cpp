#include "roadmap/file_codec.hpp"

#include <algorithm>

#include "internal/bit_array.hpp"
#include "voxroad/version.hpp"

namespace voxroad::file_codec {

namespace {

/// A stored normal counts as unit when its length is within this of 1 (the writer stores
/// normals normalised to rounding, ~1e-16).
constexpr double kUnitNormalTolerance = 1e-9;

// True if cubes of `tile_voxels` from the map's corner (the tiles of files before version 8)
// are not the equal cores of TileLayout: along some axis longer than a cube and not a multiple.
bool cubesDifferFromEqualCores(int tile_voxels, const Vec3i& dims) {
  if (tile_voxels <= 0) return false;
  for (int k = 0; k < 3; ++k) {
    if (dims[k] > tile_voxels && dims[k] % tile_voxels != 0) return true;
  }
  return false;
}

// The build record (version 6): the graph options and the bridge count, each when recorded;
// version 7 adds the graph's option bits (contact edges), which version 6 keeps at 0; version 8
// whether the cover's tiles are the cubes of an earlier file (RoadmapContent::cubic_tiles).
void readBuildRecord(Reader& in, std::uint32_t version, RoadmapContent& rm) {
  const std::uint8_t flags = in.u8("build record flags");
  if ((flags & ~(kRecordedGraph | kRecordedBridges)) != 0) {
    in.fail("build record flags must be below 4, got ", int{flags});
  }
  const std::uint8_t graph_bits = in.u8("graph option bits");
  if (version < 7 && graph_bits != 0) in.fail("reserved build record bytes must be 0");
  if ((graph_bits & ~kGraphContactEdges) != 0) {
    in.fail("graph option bits must be below 2, got ", int{graph_bits});
  }
  const std::uint8_t layout = in.u8("tile layout");
  if (version < 8 && layout != 0) in.fail("reserved build record bytes must be 0");
  if (layout > 1) in.fail("tile layout must be 0 (equal cores) or 1 (cubes), got ", int{layout});
  rm.cubic_tiles = layout == 1;
  if (in.u8("reserved build record byte") != 0) in.fail("reserved build record bytes must be 0");
  const double min_overlap_radius_m = in.f64("graph min_overlap_radius_m");
  const std::uint32_t bridges = in.u32("bridge regions");
  if ((flags & kRecordedGraph) == 0 && graph_bits != 0) {
    in.fail("graph options not recorded but their bits are ", int{graph_bits});
  }
  if ((flags & kRecordedGraph) != 0) {
    GraphOptions g;
    g.min_overlap_radius_m = min_overlap_radius_m;
    g.contact_edges = (graph_bits & kGraphContactEdges) != 0;
    try {
      g.validate();
    } catch (const InputError& e) {
      in.fail("invalid graph options: ", e.what());
    }
    rm.graph = g;
  } else if (min_overlap_radius_m != 0.0) {
    in.fail("graph options not recorded but min_overlap_radius_m is ", min_overlap_radius_m);
  }
  if ((flags & kRecordedBridges) != 0) {
    rm.bridge_regions = bridges;
  } else if (bridges != 0) {
    in.fail("bridge count not recorded but it is ", bridges);
  }
}

}  // namespace

void writeHeader(Writer& out, const Roadmap& roadmap, std::uint32_t version) {
  const MapInfo& m = roadmap.map();
  for (char c : kMagic)
    out.u8(static_cast<std::uint8_t>(c));
  out.u32(version);
  out.u32(m.frame.isPlanar() ? kFlag2dMap : 0);
  for (int k = 0; k < 3; ++k)
    out.i32(m.frame.dims()[k]);
  out.f64(m.frame.resolutionM());
  out.vec3(m.frame.cornerM());
  out.f64(m.robot.radius_m);
  out.string(m.source);
  out.string(toString(m.unknown_policy));
  out.string(std::string("voxroad ") + kVersion);

  // Robot body (version 3).
  out.u8(static_cast<std::uint8_t>(m.robot.shape));
  out.u8(0);
  out.u8(0);
  out.u8(0);
  out.vec3(m.robot.half_extents_m);
  out.f64(m.robot.height_m);

  const DecompositionOptions& d = roadmap.decomposition();
  out.u8(d.mode == ExpansionMode::kLegacy ? 0 : 1);
  out.u8(d.remove_redundant ? 1 : 0);
  out.u8(d.compute_interior_point ? 1 : 0);
  out.u8(0);
  out.i32(d.max_expansions);

  // Cover options (version 2): all zero when not recorded.
  const std::optional<CoverOptions>& c = roadmap.cover();
  VOXROAD_ASSERT(!c || (c->decomposition.mode == d.mode &&
                        c->decomposition.max_expansions == d.max_expansions),
                 "the cover options' decomposition differs from the roadmap's");
  out.u8(c ? 1 : 0);
  out.u8(c && c->seeding == SeedingStrategy::kScanOrder ? 1 : 0);
  out.u8(c ? static_cast<std::uint8_t>((c->prune_redundant ? 1 : 0) |
                                       (c->legacy_candidates ? 2 : 0) | (c->centre_repair ? 4 : 0))
           : 0);
  out.u8(0);
  out.i32(c ? c->legacy_max_expansions : 0);
  out.i32(c ? c->centre_repair_expansions : 0);
  out.f64(c ? c->centre_coverage_goal : 0.0);
  // Tiles of the cover (version 5).
  if (version >= 5) out.u32(c ? static_cast<std::uint32_t>(c->tile_voxels) : 0);
  if (version < 6) return;
  // The build record (version 6).
  const std::optional<GraphOptions>& g = roadmap.graphOptions();
  const std::optional<std::size_t>& bridges = roadmap.bridgeRegions();
  out.u8(static_cast<std::uint8_t>((g ? kRecordedGraph : 0) | (bridges ? kRecordedBridges : 0)));
  out.u8(version >= 7 && g && g->contact_edges ? kGraphContactEdges : 0);
  out.u8(version >= 8 && roadmap.cubicTiles() ? 1 : 0);
  out.u8(0);
  out.f64(g ? g->min_overlap_radius_m : 0.0);
  out.u32(bridges ? static_cast<std::uint32_t>(*bridges) : 0);
}

void readHeader(Reader& in, std::uint32_t version, RoadmapContent& rm) {
  const std::uint32_t flags = in.u32("flags");
  if (version < 4 && flags != 0) in.fail("reserved flags must be 0");
  if ((flags & ~kFlag2dMap) != 0) in.fail("unknown flags ", flags, " (bit 0, a 2D map, is known)");

  MapInfo& m = rm.map;
  Vec3i dims;
  for (int k = 0; k < 3; ++k) {
    dims[k] = in.i32("map dims");
    if (dims[k] <= 0) in.fail("map dimension ", k, " must be positive, got ", dims[k]);
  }
  const std::uint64_t voxel_count = static_cast<std::uint64_t>(dims.x()) *
                                    static_cast<std::uint64_t>(dims.y()) *
                                    static_cast<std::uint64_t>(dims.z());
  if (voxel_count > std::numeric_limits<std::uint32_t>::max()) {
    in.fail("map has ", voxel_count, " voxels, more than 32-bit voxel indices allow");
  }
  const double resolution_m = in.f64("resolution_m");
  if (!(resolution_m > 0.0)) in.fail("resolution_m must be positive, got ", resolution_m);
  const Vec3 corner_m = in.vec3("corner_m");
  try {
    m.frame = VoxelFrame(dims, resolution_m, corner_m, "map frame");
    if ((flags & kFlag2dMap) != 0) m.frame = m.frame.asPlanar();
  } catch (const InputError& e) {
    in.fail(e.what());
  }
  const double radius_m = in.f64("robot radius_m");
  if (radius_m < 0.0) in.fail("robot radius_m must be >= 0, got ", radius_m);
  m.source = in.string("source string");
  const std::string unknown = in.string("unknown policy string");
  if (unknown != "occupied" && unknown != "free") {
    in.fail("unknown policy must be 'occupied' or 'free', got '", unknown, "'");
  }
  m.unknown_policy = parseUnknownPolicy(unknown);
  if (version >= 3) {
    rm.writer = in.string("writer string");
    const std::uint8_t shape = in.u8("robot shape");
    if (shape > static_cast<std::uint8_t>(RobotShape::kCylinder)) {
      in.fail("robot shape must be 0 to 3, got ", static_cast<int>(shape));
    }
    for (int k = 0; k < 3; ++k) {
      if (in.u8("reserved robot byte") != 0) in.fail("reserved robot bytes must be 0");
    }
    m.robot.shape = static_cast<RobotShape>(shape);
    m.robot.radius_m = radius_m;
    m.robot.half_extents_m = in.vec3("robot half_extents_m");
    m.robot.height_m = in.f64("robot height_m");
    try {
      m.robot.validate();
    } catch (const InputError& e) {
      in.fail("invalid robot body: ", e.what());
    }
  } else {
    // Versions 1-2 record a sphere radius, applied by voxel centre distance.
    m.robot = RobotBody::sphere(radius_m);
    m.robot_clearance_exact = radius_m == 0.0;
  }

  DecompositionOptions& d = rm.decomposition;
  const std::uint8_t mode = in.u8("expansion mode");
  if (mode > 1) in.fail("expansion mode must be 0 or 1, got ", static_cast<int>(mode));
  d.mode = mode == 0 ? ExpansionMode::kLegacy : ExpansionMode::kShapeAware;
  d.remove_redundant = in.flag("remove_redundant");
  d.compute_interior_point = in.flag("compute_interior_point");
  if (in.u8("reserved options byte") != 0) in.fail("reserved options byte must be 0");
  d.max_expansions = in.i32("max_expansions");
  try {
    d.validate();
  } catch (const InputError& e) {
    in.fail("invalid decomposition options: ", e.what());
  }

  if (version < 2) return;
  const bool recorded = in.flag("cover options flag");
  CoverOptions c;
  c.decomposition = d;
  const std::uint8_t seeding = in.u8("seeding");
  if (seeding > 1 || (!recorded && seeding != 0)) {
    in.fail("seeding must be ", recorded ? "0 or 1" : "0 (options not recorded)", ", got ",
            static_cast<int>(seeding));
  }
  const std::uint8_t cover_flags = in.u8("cover flags");
  if (cover_flags > 7 || (!recorded && cover_flags != 0)) {
    in.fail("cover flags must be ", recorded ? "below 8" : "0 (options not recorded)", ", got ",
            static_cast<int>(cover_flags));
  }
  if (in.u8("reserved cover byte") != 0) in.fail("reserved cover byte must be 0");
  c.legacy_max_expansions = in.i32("legacy_max_expansions");
  c.centre_repair_expansions = in.i32("centre_repair_expansions");
  c.centre_coverage_goal = in.f64("centre_coverage_goal");
  const std::uint32_t tile_voxels = version >= 5 ? in.u32("cover tile_voxels") : 0;
  if (version >= 6) readBuildRecord(in, version, rm);
  if (!recorded && rm.cubic_tiles) in.fail("tile layout 1 (cubes) but no cover options recorded");
  if (!recorded) {
    if (c.legacy_max_expansions != 0 || c.centre_repair_expansions != 0 ||
        c.centre_coverage_goal != 0.0 || tile_voxels != 0) {
      in.fail(
          "cover options not recorded but legacy_max_expansions, "
          "centre_repair_expansions, centre_coverage_goal or tile_voxels is not 0");
    }
    return;
  }
  c.seeding = seeding == 0 ? SeedingStrategy::kMaxClearance : SeedingStrategy::kScanOrder;
  c.prune_redundant = (cover_flags & 1) != 0;
  c.legacy_candidates = (cover_flags & 2) != 0;
  c.centre_repair = (cover_flags & 4) != 0;
  if (tile_voxels > static_cast<std::uint32_t>(std::numeric_limits<std::int32_t>::max())) {
    in.fail("cover tile_voxels ", tile_voxels, " is above 2^31 - 1");
  }
  c.tile_voxels = static_cast<int>(tile_voxels);
  try {
    c.validate();
  } catch (const InputError& e) {
    in.fail("invalid cover options: ", e.what());
  }
  rm.cover = c;
  // Version 8 cuts each axis into equal cores; the versions before cut cubes of tile_voxels.
  const bool cubes_differ = cubesDifferFromEqualCores(c.tile_voxels, rm.map.frame.dims());
  if (version < 8) {
    rm.cubic_tiles = cubes_differ;
  } else if (rm.cubic_tiles && !cubes_differ) {
    in.fail("tile layout 1 (cubes), but cubes of ", c.tile_voxels,
            " voxels are the equal cores of this map");
  }
}

void writeOccupancyRuns(Writer& out, const Roadmap& roadmap) {
  const std::size_t voxel_count = roadmap.frame().voxelCount();
  const std::vector<std::uint64_t>& bits = roadmap.occupancyBits();
  // Word by word: a run ends at the next bit that differs from its own value.
  bool occupied = false;
  std::size_t run_start = 0;
  for (std::size_t w = 0; w < bits.size(); ++w) {
    for (;;) {
      const std::uint64_t word = occupied ? ~bits[w] : bits[w];  // set where the run ends
      const std::size_t from = std::max(run_start, 64 * w) - 64 * w;
      if (from >= 64) break;
      const std::uint64_t ahead = from == 0 ? word : word & (~std::uint64_t{0} << from);
      if (ahead == 0) break;
      const std::size_t end = 64 * w + static_cast<std::size_t>(__builtin_ctzll(ahead));
      if (end >= voxel_count) break;  // the bits past the last voxel
      out.varint(end - run_start);
      run_start = end;
      occupied = !occupied;
    }
  }
  out.varint(voxel_count - run_start);
}

void readOccupancyRuns(Reader& in, std::size_t limit, RoadmapContent& rm) {
  const std::uint64_t voxel_count = rm.map.frame.voxelCount();
  rm.occupancy_bits.assign(static_cast<std::size_t>((voxel_count + 63) / 64), 0);
  std::uint64_t filled = 0;
  bool occupied = false;
  bool first = true;
  while (filled < voxel_count) {
    const std::uint64_t run = in.varint(limit, "occupancy runs");
    if (run > voxel_count - filled) in.fail("occupancy runs exceed the map size");
    if (run == 0 && !first) in.fail("occupancy has an empty run after the first");
    if (occupied && run > 0) setBits(rm.occupancy_bits, filled, filled + run - 1);
    filled += run;
    occupied = !occupied;
    first = false;
  }
  if (in.pos() != limit) in.fail("occupancy runs do not fill their byte length exactly");
}

HPolytope readRows(Reader& in, std::uint32_t rows, const char* what) {
  HPolytope::Matrix A(rows, 3);
  Eigen::VectorXd b(rows);
  for (std::uint32_t i = 0; i < rows; ++i) {
    const std::size_t at = in.pos();
    for (int k = 0; k < 3; ++k)
      A(i, k) = in.f64(what);
    b[i] = in.f64(what);
    const double norm = A.row(i).norm();
    if (std::abs(norm - 1.0) > kUnitNormalTolerance) {
      in.fail(what, " row ", i, " (starting at byte ", at, ") has a normal of length ", norm,
              ", expected a unit normal");
    }
  }
  return HPolytope::fromUnitRows(A, b);
}

}  // namespace voxroad::file_codec
