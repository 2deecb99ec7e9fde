#include "roadmap/roadmap_file_v4.hpp"

#include <algorithm>
#include <optional>
#include <utility>
#include <vector>

#include "internal/bit_array.hpp"

namespace voxroad::file_v4 {

using file_codec::Bytes;
using file_codec::Reader;
using file_codec::readRows;
using file_codec::Writer;

namespace {

/// Bytes of the fixed part of a region record (seed, box, interior point, radius, row counts,
/// voxel count and voxel byte length), rows and voxel bytes excluded.
constexpr std::size_t kRegionFixedBytes = 9 * 4 + 4 * 8 + 2 * 4 + 2 * 8;
constexpr std::size_t kRowBytes = 4 * 8;
constexpr std::size_t kEdgeBytes = 2 * 4 + 5 * 8;
constexpr std::size_t kChecksumBytes = 8;
/// Rows of a bounded polytope in 3D: at least 4.
constexpr std::uint32_t kMinRows = 4;

bool voxelInside(const Voxel& v, const Vec3i& dims) {
  return v.x >= 0 && v.y >= 0 && v.z >= 0 && v.x < dims.x() && v.y < dims.y() && v.z < dims.z();
}

// Reads region `id`; its convex grid (checked: sorted, in the map and the box, holding the seed)
// goes to `voxels`, not to the region.
Region readRegion(Reader& in, std::size_t id, const Vec3i& dims, std::size_t voxel_count,
                  VoxelRuns& voxels) {
  Region r;
  r.seed = in.voxel("region seed");
  if (!voxelInside(r.seed, dims)) {
    in.fail("region ", id, " has its seed (", r.seed.x, ", ", r.seed.y, ", ", r.seed.z,
            ") outside the map");
  }
  r.box.lo = in.voxel("region box");
  r.box.hi = in.voxel("region box");
  if (!voxelInside(r.box.lo, dims) || !voxelInside(r.box.hi, dims) || r.box.lo.x > r.box.hi.x ||
      r.box.lo.y > r.box.hi.y || r.box.lo.z > r.box.hi.z) {
    in.fail("region ", id, " has an empty box or a box outside the map");
  }
  r.interior_point_m = in.vec3("region interior point");
  r.inscribed_radius_m = in.f64("region inscribed radius");
  if (r.inscribed_radius_m < 0.0) {
    in.fail("region ", id, " has a negative inscribed radius ", r.inscribed_radius_m);
  }
  const std::uint32_t raw_rows = in.u32("region raw row count");
  const std::uint32_t rows = in.u32("region row count");
  if (raw_rows < kMinRows || rows < kMinRows || rows > raw_rows) {
    in.fail("region ", id, " has ", raw_rows, " raw and ", rows,
            " irredundant rows; need 4 <= irredundant <= raw");
  }
  in.need((static_cast<std::size_t>(raw_rows) + rows) * kRowBytes, "region rows");
  r.polytope_raw = readRows(in, raw_rows, "region raw polytope");
  r.polytope = readRows(in, rows, "region polytope");

  const std::uint64_t count = in.u64("region voxel count");
  const std::uint64_t bytes = in.u64("region voxel byte length");
  if (bytes > in.remaining()) {
    in.fail("truncated: region ", id, " voxels need ", bytes, " bytes but only ", in.remaining(),
            " remain");
  }
  // Every varint takes at least one byte, so the count is bounded before allocating.
  if (count == 0 || count > bytes) {
    in.fail("region ", id, " has ", count, " voxels in ", bytes, " bytes");
  }
  const std::size_t limit = in.pos() + static_cast<std::size_t>(bytes);
  voxels.clear();
  std::uint64_t value = 0;
  // The voxel's coordinates, carried along with the deltas (a division only when a delta
  // leaves the row).
  const auto nx = static_cast<std::uint64_t>(dims.x());
  const auto ny = static_cast<std::uint64_t>(dims.y());
  std::uint64_t x = 0, y = 0, z = 0;
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::uint64_t delta = in.varint(limit, "region voxels");
    if (i > 0 && delta == 0) in.fail("region ", id, " voxels are not strictly increasing");
    if (delta >= voxel_count || value + delta >= voxel_count) {
      in.fail("region ", id, " has a voxel index outside the map (", voxel_count, " voxels)");
    }
    value += delta;
    voxels.push_back(static_cast<std::uint32_t>(value));
    x += delta;
    if (x >= nx) {
      y += x / nx;
      x %= nx;
      if (y >= ny) {
        z += y / ny;
        y %= ny;
      }
    }
    if (!r.box.contains(Voxel{static_cast<int>(x), static_cast<int>(y), static_cast<int>(z)})) {
      in.fail("region ", id, " has a voxel outside its box");
    }
  }
  if (in.pos() != limit) in.fail("region ", id, " voxel bytes do not match their length");
  const std::uint64_t seed_linear =
      static_cast<std::uint64_t>(r.seed.x) +
      static_cast<std::uint64_t>(dims.x()) *
          (static_cast<std::uint64_t>(r.seed.y) + static_cast<std::uint64_t>(dims.y()) * r.seed.z);
  if (!voxels.contains(seed_linear)) {
    in.fail("region ", id, " does not contain its seed voxel");
  }
  return r;
}

}  // namespace

Bytes encode(const Roadmap& roadmap) {
  const std::size_t voxel_count = roadmap.frame().voxelCount();
  Writer out;
  file_codec::writeHeader(out, roadmap, 4);
  out.u64(voxel_count);
  const std::size_t occupancy = out.beginBlock();
  file_codec::writeOccupancyRuns(out, roadmap);
  out.endBlock(occupancy);
  out.u64(roadmap.regions().size());
  for (const Region& r : roadmap.regions()) {
    out.voxel(r.seed);
    out.voxel(r.box.lo);
    out.voxel(r.box.hi);
    out.vec3(r.interior_point_m);
    out.f64(r.inscribed_radius_m);
    out.u32(static_cast<std::uint32_t>(r.polytope_raw.rows()));
    out.u32(static_cast<std::uint32_t>(r.polytope.rows()));
    out.rows(r.polytope_raw);
    out.rows(r.polytope);
    out.u64(r.voxels.size());
    const std::size_t voxels = out.beginBlock();
    std::uint32_t previous = 0;
    for (const std::uint32_t v : r.voxels) {
      out.varint(v - previous);
      previous = v;
    }
    out.endBlock(voxels);
  }
  const std::vector<RegionEdgeRecord> edges = roadmap.edges();
  out.u64(edges.size());
  for (const RegionEdgeRecord& e : edges) {
    out.u32(e.u);
    out.u32(e.v);
    out.vec3(e.edge.witness_m);
    out.f64(e.edge.overlap_radius_m);
    out.f64(e.edge.length_m);
  }
  out.u64(file_codec::fnv1a64(out.bytes().data(), out.size()));
  return std::move(out.bytes());
}

Roadmap decode(const std::string& path, const Bytes& bytes, std::uint32_t version,
               const RoadmapLoadOptions& options) {
  if (bytes.size() < file_codec::kPrefixBytes + kChecksumBytes) {
    throwInputError("roadmap file '", path, "': truncated: ", bytes.size(),
                    " bytes, too short for the header");
  }
  Reader in(path, bytes.data(), bytes.size() - kChecksumBytes);
  in.skip(file_codec::kPrefixBytes);
  RoadmapContent rm;
  file_codec::readHeader(in, version, rm);
  const Vec3i dims = rm.map.frame.dims();
  const std::uint64_t voxel_count = rm.map.frame.voxelCount();
  if (in.u64("occupancy voxel count") != voxel_count) {
    in.fail("occupancy voxel count does not match the map dims (", voxel_count, " voxels)");
  }
  const std::uint64_t rle_bytes = in.u64("occupancy byte length");
  if (rle_bytes > in.remaining()) {
    in.fail("truncated: occupancy needs ", rle_bytes, " bytes but only ", in.remaining(),
            " remain");
  }
  const std::size_t rle_end = in.pos() + static_cast<std::size_t>(rle_bytes);
  file_codec::readOccupancyRuns(in, rle_end, rm);
  if (options.after_occupancy) options.after_occupancy(rm.map, rm.occupancy_bits);

  const std::uint64_t region_count = in.u64("region count");
  if (region_count > in.remaining() / kRegionFixedBytes) {
    in.fail("region count ", region_count, " does not fit the remaining ", in.remaining(),
            " bytes");
  }
  rm.regions.reserve(static_cast<std::size_t>(region_count));
  VoxelRuns voxels;
  for (std::size_t id = 0; id < region_count; ++id) {
    rm.regions.push_back(readRegion(in, id, dims, static_cast<std::size_t>(voxel_count), voxels));
    for (const VoxelRuns::Run& run : voxels.runs()) {
      const std::optional<std::uint64_t> v = firstSetBit(rm.occupancy_bits, run.first, run.end());
      if (v) in.fail("region ", id, " contains occupied voxel ", *v);
    }
    if (options.keep_voxels) std::swap(rm.regions.back().voxels, voxels);
  }

  const std::uint64_t edge_count = in.u64("edge count");
  if (edge_count > in.remaining() / kEdgeBytes) {
    in.fail("edge count ", edge_count, " does not fit the remaining ", in.remaining(), " bytes");
  }
  std::vector<RegionEdgeRecord> edges;
  edges.reserve(static_cast<std::size_t>(edge_count));
  std::pair<std::uint32_t, std::uint32_t> previous{0, 0};
  for (std::uint64_t i = 0; i < edge_count; ++i) {
    const std::uint32_t u = in.u32("edge endpoint");
    const std::uint32_t v = in.u32("edge endpoint");
    if (u >= v || v >= region_count) {
      in.fail("edge ", i, " has endpoints (", u, ", ", v, "); need u < v < region count ",
              region_count);
    }
    if (i > 0 && !(previous < std::make_pair(u, v))) {
      in.fail("edge ", i, " is out of order or a duplicate");
    }
    previous = {u, v};
    RegionEdge e;
    e.witness_m = in.vec3("edge witness");
    e.overlap_radius_m = in.f64("edge overlap radius");
    e.length_m = in.f64("edge length");
    if (e.overlap_radius_m < 0.0 || e.length_m < 0.0) {
      in.fail("edge ", i, " has a negative radius or length");
    }
    edges.push_back({u, v, e});
  }
  if (in.remaining() != 0) {
    in.fail(in.remaining(), " unexpected bytes before the checksum");
  }
  std::uint64_t stored = 0;
  for (int i = 0; i < 8; ++i) {
    stored |= static_cast<std::uint64_t>(bytes[bytes.size() - kChecksumBytes + i]) << (8 * i);
  }
  if (stored != file_codec::fnv1a64(bytes.data(), bytes.size() - kChecksumBytes)) {
    throwInputError("roadmap file '", path, "': checksum mismatch (file corrupted)");
  }
  rm.edges = std::move(edges);
  try {
    return Roadmap(std::move(rm));
  } catch (const InputError& e) {
    throwInputError("roadmap file '", path, "': ", e.what());
  }
}

}  // namespace voxroad::file_v4
