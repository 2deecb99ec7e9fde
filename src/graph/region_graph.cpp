#include "voxroad/graph/region_graph.hpp"

#include <algorithm>
#include <atomic>
#include <boost/graph/connected_components.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <utility>

#include "graph/region_edges.hpp"
#include "graph/witness_lattice.hpp"
#include "internal/bit_array.hpp"
#include "internal/disjoint_sets.hpp"
#include "internal/free_heap.hpp"
#include "internal/huge_page_allocator.hpp"
#include "internal/run_on_threads.hpp"
#include "voxroad/error.hpp"

namespace voxroad {

namespace {

double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

/// Voxels per block of the index build: a block's lists (about 9 regions per free voxel on the
/// MovingAI maps) stay in the L2 cache while they are written.
constexpr std::size_t kIndexBlockVoxels = 4096;

/// Fills a CSR index with offsets of type Offset (32 or 64 bits), block by block of linear
/// voxel indices, so that offsets and ids are written in order: each block takes the regions
/// with voxels in it in ascending id order (each voxel's list comes out sorted), counts, then
/// writes its lists, and moves every region on to the block of its next voxel. Writing region by
/// region instead scatters into the whole index (on a 27 M voxel map with 179 M entries, most
/// writes miss the cache).
template <typename Offset>
void fillIndex(const std::vector<Region>& regions, std::size_t grid_voxels,
               HugePageVector<Offset>& offsets, HugePageVector<std::uint32_t>& ids) {
  constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  std::size_t total = 0;
  for (const Region& r : regions)
    total += r.voxels.size();
  offsets.resize(grid_voxels + 1);
  // Room for the connectivity bridges that VoxelRegionIndex::append inserts in place (address
  // space only until used).
  ids.reserve(total + total / 64 + 4096);
  ids.resize(total);
  const std::size_t blocks = (grid_voxels + kIndexBlockVoxels - 1) / kIndexBlockVoxels;
  // Regions waiting for a block: singly linked lists through next_region, one per block.
  std::vector<std::uint32_t> head(blocks, kNone), next_region(regions.size(), kNone);
  std::vector<VoxelRuns::const_iterator> cursor(regions.size());  // next voxel of each region
  for (std::size_t id = 0; id < regions.size(); ++id)
    cursor[id] = regions[id].voxels.begin();
  const auto queue = [&](std::uint32_t id) {
    if (cursor[id] == regions[id].voxels.end()) return;
    VOXROAD_ASSERT(*cursor[id] < grid_voxels, "region voxel outside the map");
    const std::size_t block = *cursor[id] / kIndexBlockVoxels;
    next_region[id] = head[block];
    head[block] = id;
  };
  for (std::size_t id = regions.size(); id-- > 0;)
    queue(static_cast<std::uint32_t>(id));
  std::vector<std::uint32_t> here;
  std::vector<Offset> fill(kIndexBlockVoxels);
  Offset written = 0;
  for (std::size_t block = 0; block < blocks; ++block) {
    here.clear();
    for (std::uint32_t id = head[block]; id != kNone; id = next_region[id])
      here.push_back(id);
    std::sort(here.begin(), here.end());
    const std::size_t first = block * kIndexBlockVoxels;
    const std::size_t last = std::min(grid_voxels, first + kIndexBlockVoxels);
    std::fill(fill.begin(), fill.end(), 0);
    for (const std::uint32_t id : here) {
      const VoxelRuns::const_iterator end = regions[id].voxels.end();
      for (auto k = cursor[id]; k != end && *k < last; ++k)
        ++fill[*k - first];
    }
    for (std::size_t i = 0; i < last - first; ++i) {
      offsets[first + i] = written;
      const Offset count = fill[i];
      fill[i] = written;
      written += count;
    }
    for (const std::uint32_t id : here) {
      const VoxelRuns::const_iterator end = regions[id].voxels.end();
      auto k = cursor[id];
      for (; k != end && *k < last; ++k)
        ids[static_cast<std::size_t>(fill[*k - first]++)] = id;
      cursor[id] = k;
      queue(id);
    }
  }
  offsets[grid_voxels] = written;
  VOXROAD_ASSERT(static_cast<std::size_t>(written) == total, "region voxels not increasing");
}

/// A region's grid as bits over its box: bit (x - lo.x) + nx * ((y - lo.y) + ny * (z - lo.z)).
class BoxBits {
 public:
  void assign(const VoxelFrame& frame, const Region& r) {
    clear(r.box);
    r.voxels.forEachRowPart(frame.dims().x(), [&](std::uint32_t first, std::uint32_t count) {
      const std::size_t at = local(frame.voxelOfIndex(first));
      setBits(bits_, at, at + count - 1);
      return true;
    });
  }
  /// The voxels of r and their face neighbours, as bits over r's box grown by one voxel.
  void assignDilated(const VoxelFrame& frame, const Region& r) {
    clear(VoxelBox{Voxel{r.box.lo.x - 1, r.box.lo.y - 1, r.box.lo.z - 1},
                   Voxel{r.box.hi.x + 1, r.box.hi.y + 1, r.box.hi.z + 1}});
    r.voxels.forEachRowPart(frame.dims().x(), [&](std::uint32_t first, std::uint32_t count) {
      const Voxel at = frame.voxelOfIndex(first);
      const auto row = [&](int x0, int x1, int y, int z) {
        setBits(bits_, local(Voxel{x0, y, z}), local(Voxel{x1, y, z}));
      };
      const int last = at.x + static_cast<int>(count) - 1;
      row(at.x - 1, last + 1, at.y, at.z);
      row(at.x, last, at.y - 1, at.z);
      row(at.x, last, at.y + 1, at.z);
      row(at.x, last, at.y, at.z - 1);
      row(at.x, last, at.y, at.z + 1);
      return true;
    });
  }
  bool contains(const Voxel& v) const { return box_.contains(v) && testBit(bits_, local(v)); }
  /// Whether a voxel x0..x1 (inclusive) of row (y, z) is set.
  bool anyInRow(int x0, int x1, int y, int z) const {
    if (y < box_.lo.y || y > box_.hi.y || z < box_.lo.z || z > box_.hi.z) return false;
    x0 = std::max(x0, box_.lo.x);
    x1 = std::min(x1, box_.hi.x);
    if (x0 > x1) return false;
    const std::size_t first = local(Voxel{x0, y, z});
    return firstSetBit(bits_, first, first + static_cast<std::size_t>(x1 - x0) + 1).has_value();
  }

 private:
  // No bit set, over `box`.
  void clear(const VoxelBox& box) {
    box_ = box;
    nx_ = box_.hi.x - box_.lo.x + 1;
    ny_ = box_.hi.y - box_.lo.y + 1;
    const std::size_t cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_) *
                              static_cast<std::size_t>(box_.hi.z - box_.lo.z + 1);
    bits_.assign((cells + 63) / 64, 0);
  }
  std::size_t local(const Voxel& v) const {
    return static_cast<std::size_t>(v.x - box_.lo.x) +
           static_cast<std::size_t>(nx_) *
               (static_cast<std::size_t>(v.y - box_.lo.y) +
                static_cast<std::size_t>(ny_) * static_cast<std::size_t>(v.z - box_.lo.z));
  }
  VoxelBox box_;
  int nx_ = 0, ny_ = 0;
  std::vector<std::uint64_t> bits_;
};

/// Candidate pairs (a, b), a < b, sorted, of regions sharing a voxel. Pairs of overlapping
/// boxes come from a sweep along the map's longest axis; each is then tested for a shared voxel
/// (which lies in both boxes) against a's voxels as bits, stopping at the first hit. Listing
/// partners voxel by voxel through the index instead visits every pair once per shared voxel,
/// about 130 times per pair on the forest maps.
/// With `fresh` (a flag per region), only the pairs with a flagged end. On `threads` threads, by
/// chunks of regions a, each with its own bit set; the pairs come out in the same order.
/// With `contacts`, also the pairs (a, b), a < b, sorted, that share no voxel but have a voxel
/// each on the two sides of a voxel face (boxes overlapping or touching, then the face test
/// against a's bits): the candidates of contact edges whose polytopes cannot overlap.
using RegionPairs = std::vector<std::pair<std::uint32_t, std::uint32_t>>;
RegionPairs candidatePairs(const OccupancyGrid& grid, const std::vector<Region>& regions,
                           int threads, const std::vector<std::uint8_t>* fresh = nullptr,
                           RegionPairs* contacts = nullptr) {
  const std::size_t n = regions.size();
  const Vec3i dims = grid.dims();
  const int axis = dims.x() >= dims.y() && dims.x() >= dims.z() ? 0 : dims.y() >= dims.z() ? 1 : 2;
  const auto at = [](const Voxel& v, int k) { return k == 0 ? v.x : k == 1 ? v.y : v.z; };
  const auto lo = [&](std::size_t r) { return at(regions[r].box.lo, axis); };
  const auto hi = [&](std::size_t r) { return at(regions[r].box.hi, axis); };
  std::vector<std::uint32_t> order(n);
  for (std::size_t r = 0; r < n; ++r)
    order[r] = static_cast<std::uint32_t>(r);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t x, std::uint32_t y) { return lo(x) < lo(y); });
  // Pairs of overlapping boxes. The boxes still open along the axis are kept by value, one
  // array per coordinate, and both tests are branch-free: with a few hundred open boxes per
  // region, mispredicted branches made up most of the sweep's time.
  const int across[2] = {(axis + 1) % 3, (axis + 2) % 3};
  // With contacts, boxes one voxel apart count too (a face between them).
  const int reach = contacts ? 1 : 0;
  // The pairs of the boxes at positions [first, last) of the order with those before them.
  // A box before `first` is still open there if it reaches the first box's start, so segments
  // of the order can be swept on their own; the pairs are a set (grouped and sorted below), so
  // the result does not depend on how the order is cut.
  const auto sweep = [&](std::size_t first, std::size_t last) {
    std::vector<int> open_hi, open_lo1, open_hi1, open_lo2, open_hi2;
    std::vector<std::uint32_t> open_id;
    const auto keep = [&](std::uint32_t r) {
      const VoxelBox& box = regions[r].box;
      open_hi.push_back(hi(r));
      open_lo1.push_back(at(box.lo, across[0]));
      open_hi1.push_back(at(box.hi, across[0]));
      open_lo2.push_back(at(box.lo, across[1]));
      open_hi2.push_back(at(box.hi, across[1]));
      open_id.push_back(r);
    };
    if (first < last) {
      for (std::size_t k = 0; k < first; ++k) {
        if (hi(order[k]) + reach >= lo(order[first])) keep(order[k]);
      }
    }
    std::size_t open = open_id.size();
    const std::size_t room = open + (last - first);
    for (auto* v : {&open_hi, &open_lo1, &open_hi1, &open_lo2, &open_hi2})
      v->resize(room);
    open_id.resize(room);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> overlapping;
    std::size_t found = 0;
    for (std::size_t position = first; position < last; ++position) {
      const std::uint32_t r = order[position];
      const VoxelBox& box = regions[r].box;
      const int begin = lo(r);
      const int lo1 = at(box.lo, across[0]), hi1 = at(box.hi, across[0]);
      const int lo2 = at(box.lo, across[1]), hi2 = at(box.hi, across[1]);
      if (overlapping.size() < found + open) overlapping.resize(2 * (found + open));
      std::size_t kept = 0;
      for (std::size_t k = 0; k < open; ++k) {
        const int h = open_hi[k], l1 = open_lo1[k], h1 = open_hi1[k], l2 = open_lo2[k],
                  h2 = open_hi2[k];
        const std::uint32_t id = open_id[k];
        const bool still_open = h + reach >= begin;
        open_hi[kept] = h;
        open_lo1[kept] = l1;
        open_hi1[kept] = h1;
        open_lo2[kept] = l2;
        open_hi2[kept] = h2;
        open_id[kept] = id;
        kept += still_open;
        // Boxes opened earlier start at or before this one along the axis.
        overlapping[found] = {std::min(r, id), std::max(r, id)};
        found += still_open & (l1 <= hi1 + reach) & (lo1 <= h1 + reach) & (l2 <= hi2 + reach) &
                 (lo2 <= h2 + reach);
      }
      open = kept;
      open_hi[open] = hi(r);
      open_lo1[open] = lo1;
      open_hi1[open] = hi1;
      open_lo2[open] = lo2;
      open_hi2[open] = hi2;
      open_id[open] = r;
      ++open;
    }
    overlapping.resize(found);
    return overlapping;
  };
  const std::size_t segments = std::min<std::size_t>(
      4 * static_cast<std::size_t>(std::max(threads, 1)), std::max<std::size_t>(n, 1));
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> swept(segments);
  runEach(threads, segments, [&](std::size_t k) {
    swept[k] = sweep(n * k / segments, n * (k + 1) / segments);
    if (fresh) {
      swept[k].erase(
          std::remove_if(swept[k].begin(), swept[k].end(),
                         [&](const auto& p) { return !(*fresh)[p.first] && !(*fresh)[p.second]; }),
          swept[k].end());
    }
  });
  // The partners of each region a, from the segments' pairs (each segment freed once read).
  std::vector<std::uint32_t> start(n + 1, 0);
  for (const auto& part : swept) {
    for (const auto& p : part)
      ++start[p.first + 1];
  }
  for (std::size_t r = 0; r < n; ++r)
    start[r + 1] += start[r];
  std::vector<std::uint32_t> partners(start[n]);
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (auto& part : swept) {
      for (const auto& p : part)
        partners[fill[p.first]++] = p.second;
      std::vector<std::pair<std::uint32_t, std::uint32_t>>().swap(part);
    }
  }
  const auto fillsBox = [](const Region& r) {
    return r.voxels.size() == static_cast<std::size_t>(r.box.hi.x - r.box.lo.x + 1) *
                                  static_cast<std::size_t>(r.box.hi.y - r.box.lo.y + 1) *
                                  static_cast<std::size_t>(r.box.hi.z - r.box.lo.z + 1);
  };
  // Chunks of regions a on the threads, each with its pairs, joined in chunk order.
  constexpr std::size_t kChunkRegions = 256;
  const std::size_t chunks = (n + kChunkRegions - 1) / kChunkRegions;
  std::vector<RegionPairs> found_in(chunks), touching_in(contacts ? chunks : 0);
  std::atomic<std::size_t> next_chunk{0};
  // Whether b's grid has a voxel in `box` (within b's box) that `bits` holds, a row part of b
  // at a time from the linear range of box.
  const auto meetsBits = [&](const BoxBits& bits, const Region& b, const VoxelBox& box) {
    bool hit = false;
    const std::uint64_t last = grid.linearIndex(box.hi);
    b.voxels.forEachRowPart(
        grid.nx(),
        [&](std::uint32_t part, std::uint32_t count) {
          if (part > last) return false;
          const Voxel at = grid.voxelOfIndex(part);
          if (at.y >= box.lo.y && at.y <= box.hi.y && at.z >= box.lo.z && at.z <= box.hi.z) {
            hit = bits.anyInRow(std::max(at.x, box.lo.x),
                                std::min(at.x + static_cast<int>(count) - 1, box.hi.x), at.y, at.z);
          }
          return !hit;
        },
        grid.linearIndex(box.lo));
    return hit;
  };
  // Whether regions a (its bits in in_a) and b share a voxel; their boxes overlap in `shared`.
  // First the voxel in the middle of the boxes' intersection (shared by most pairs; a grid that
  // fills its box holds it without a search), then b's runs in the intersection against a's bits.
  const auto sharesVoxel = [&](const BoxBits& in_a, const Region& b, const VoxelBox& shared) {
    const Voxel middle{(shared.lo.x + shared.hi.x) / 2, (shared.lo.y + shared.hi.y) / 2,
                       (shared.lo.z + shared.hi.z) / 2};
    if (in_a.contains(middle) && (fillsBox(b) || b.voxels.contains(grid.linearIndex(middle)))) {
      return true;
    }
    return meetsBits(in_a, b, shared);
  };
  // The partners b of region a that share a voxel with it, appended to `pairs`; with
  // `touching`, those that only have a face between voxels of both, appended to it.
  const auto testPartners = [&](std::size_t a, BoxBits& in_a, BoxBits& near_a, RegionPairs& pairs,
                                RegionPairs* touching) {
    const VoxelBox& box_a = regions[a].box;
    in_a.assign(grid.frame(), regions[a]);
    bool near_made = false;
    const auto begin = partners.begin() + start[a];
    const auto end = partners.begin() + start[a + 1];
    std::sort(begin, end);
    for (auto it = begin; it != end; ++it) {
      const Region& b = regions[*it];
      const VoxelBox shared{
          Voxel{std::max(box_a.lo.x, b.box.lo.x), std::max(box_a.lo.y, b.box.lo.y),
                std::max(box_a.lo.z, b.box.lo.z)},
          Voxel{std::min(box_a.hi.x, b.box.hi.x), std::min(box_a.hi.y, b.box.hi.y),
                std::min(box_a.hi.z, b.box.hi.z)}};
      // Axes on which the boxes overlap (the others: one voxel apart, with contacts only).
      const int overlapping = (shared.lo.x <= shared.hi.x) + (shared.lo.y <= shared.hi.y) +
                              (shared.lo.z <= shared.hi.z);
      if (overlapping == 3 && sharesVoxel(in_a, b, shared)) {
        pairs.emplace_back(static_cast<std::uint32_t>(a), *it);
        continue;
      }
      // Boxes that meet in an edge or a corner have no face between their voxels.
      if (touching == nullptr || overlapping < 2) continue;
      const VoxelBox near{
          Voxel{std::max(box_a.lo.x - 1, b.box.lo.x), std::max(box_a.lo.y - 1, b.box.lo.y),
                std::max(box_a.lo.z - 1, b.box.lo.z)},
          Voxel{std::min(box_a.hi.x + 1, b.box.hi.x), std::min(box_a.hi.y + 1, b.box.hi.y),
                std::min(box_a.hi.z + 1, b.box.hi.z)}};
      if (!near_made) {
        near_a.assignDilated(grid.frame(), regions[a]);
        near_made = true;
      }
      // a and b share no voxel: a voxel of b among a's voxels grown by their face neighbours
      // lies across a voxel face from one of a.
      if (meetsBits(near_a, b, near)) {
        touching->emplace_back(static_cast<std::uint32_t>(a), *it);
      }
    }
  };
  const auto workers = static_cast<int>(std::min<std::size_t>(
      static_cast<std::size_t>(std::max(threads, 1)), std::max<std::size_t>(chunks, 1)));
  runOnThreads(workers, [&](int) {
    BoxBits in_a;    // region a's voxels (stays in the cache while its partners are tested)
    BoxBits near_a;  // and with their face neighbours, when a partner needs the face test
    for (std::size_t chunk; (chunk = next_chunk++) < chunks;) {
      for (std::size_t a = chunk * kChunkRegions; a < std::min(n, (chunk + 1) * kChunkRegions);
           ++a) {
        if (start[a] != start[a + 1]) {
          testPartners(a, in_a, near_a, found_in[chunk], contacts ? &touching_in[chunk] : nullptr);
        }
      }
    }
  });
  const auto joined = [](std::vector<RegionPairs>& parts) {
    std::size_t total = 0;
    for (const auto& f : parts)
      total += f.size();
    RegionPairs pairs;
    pairs.reserve(total);
    for (auto& f : parts) {
      pairs.insert(pairs.end(), f.begin(), f.end());
      RegionPairs().swap(f);
    }
    return pairs;
  };
  if (contacts) *contacts = joined(touching_in);
  return joined(found_in);
}

/// The edge record of regions u < v with the witness ball of their intersection.
/// The witness is moved onto the map's witness lattice when the overlap leaves room for it
/// (src/graph/witness_lattice.hpp).
RegionEdgeRecord edgeRecord(const VoxelFrame& frame, const std::vector<Region>& regions,
                            std::uint32_t u, std::uint32_t v, const Witness& exact,
                            double min_radius_m) {
  const Witness w = latticeBall(frame, exact, min_radius_m).value_or(exact);
  RegionEdgeRecord e;
  e.u = u;
  e.v = v;
  e.edge.witness_m = w.point;
  e.edge.overlap_radius_m = w.radius_m;
  e.edge.length_m = (regions[u].interior_point_m - regions[v].interior_point_m).norm();
  return e;
}

/// The edge record of regions u < v whose polytopes meet in the disc `exact` of a shared facet
/// plane without overlapping: overlap radius 0, the witness on the map's witness lattice when the
/// lattice point nearest to it is still in the disc and in both polytopes.
RegionEdgeRecord contactRecord(const VoxelFrame& frame, const std::vector<Region>& regions,
                               std::uint32_t u, std::uint32_t v, const Witness& exact) {
  Eigen::Vector3d on_lattice;
  for (int k = 0; k < 3; ++k)
    on_lattice[k] = latticeCoordinate(frame, k, latticeStep(frame, k, exact.point[k]));
  const bool snapped = (on_lattice - exact.point).norm() < exact.radius_m &&
                       regions[u].polytope.contains(on_lattice) &&
                       regions[v].polytope.contains(on_lattice);
  RegionEdgeRecord e;
  e.u = u;
  e.v = v;
  e.edge.witness_m = snapped ? on_lattice : exact.point;
  e.edge.overlap_radius_m = 0.0;
  e.edge.length_m = (regions[u].interior_point_m - regions[v].interior_point_m).norm();
  return e;
}

/// What confirmPairs asks of a pair.
enum class PairTest {
  kOverlap,  ///< a shared voxel: an overlap, else (with contact edges) a contact
  kContact,  ///< a face between voxels, no shared voxel: a contact only
};

// The pairs whose polytopes intersect with interior or, with options.contact_edges, meet in a
// facet patch (LPs on options.threads threads, in chunks of the pairs (runOnChunks); the chunks'
// records are joined in chunk order, so the result does not depend on the thread count).
std::vector<RegionEdgeRecord> confirmPairs(
    const VoxelFrame& frame, const std::vector<Region>& regions,
    const std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs, const GraphOptions& options,
    PairTest test = PairTest::kOverlap) {
  auto confirm = [&](std::size_t begin, std::size_t end, std::vector<RegionEdgeRecord>& out) {
    // Most candidate pairs intersect: room for all of them costs no page that is not written.
    if (test == PairTest::kOverlap) out.reserve(end - begin);
    for (std::size_t i = begin; i < end; ++i) {
      const auto [u, v] = pairs[i];
      const Region& a = regions[u];
      const Region& b = regions[v];
      if (test == PairTest::kOverlap) {
        // Sharing a voxel implies overlapping boxes; a failure means a corrupt region.
        VOXROAD_ASSERT(a.box.overlaps(b.box), "regions share a voxel but not their boxes");
        if (const std::optional<Witness> w =
                a.polytope.intersects(b.polytope, options.min_overlap_radius_m)) {
          out.push_back(edgeRecord(frame, regions, u, v, *w, options.min_overlap_radius_m));
          continue;
        }
        if (!options.contact_edges) continue;
      }
      if (const std::optional<Witness> disc =
              a.polytope.touches(b.polytope, options.min_overlap_radius_m)) {
        out.push_back(contactRecord(frame, regions, u, v, *disc));
      }
    }
  };
  // Chunks of pairs on the threads (runOnChunks), joined in chunk order.
  constexpr std::size_t kChunkPairs = 4096;
  const std::size_t chunks = (pairs.size() + kChunkPairs - 1) / kChunkPairs;
  std::vector<RegionEdgeRecord> edges;
  if (options.threads <= 1 || chunks <= 1) {
    confirm(0, pairs.size(), edges);
    return edges;
  }
  std::vector<std::vector<RegionEdgeRecord>> confirmed(chunks);
  runOnChunks(options.threads, pairs.size(), kChunkPairs, [&](std::size_t begin, std::size_t end) {
    confirm(begin, end, confirmed[begin / kChunkPairs]);
  });
  std::size_t total = 0;
  for (const auto& part : confirmed)
    total += part.size();
  edges.reserve(total);
  for (auto& part : confirmed) {
    edges.insert(edges.end(), part.begin(), part.end());
    std::vector<RegionEdgeRecord>().swap(part);
  }
  return edges;
}

}  // namespace

// Hundreds of MB on large maps: huge pages make their first touch far cheaper.
struct VoxelRegionIndex::Arrays {
  HugePageVector<std::uint32_t> offsets32;
  HugePageVector<std::uint64_t> offsets64;
  HugePageVector<std::uint32_t> ids;
};

VoxelRegionIndex::VoxelRegionIndex() : arrays_(std::make_unique<Arrays>()) {}
VoxelRegionIndex::VoxelRegionIndex(const VoxelRegionIndex& other)
    : grid_voxels_(other.grid_voxels_),
      wide_(other.wide_),
      arrays_(std::make_unique<Arrays>(*other.arrays_)) {}
VoxelRegionIndex& VoxelRegionIndex::operator=(const VoxelRegionIndex& other) {
  if (this != &other) *this = VoxelRegionIndex(other);
  return *this;
}
// A moved-from index is an empty one of no voxels.
VoxelRegionIndex::VoxelRegionIndex(VoxelRegionIndex&& other) noexcept
    : grid_voxels_(std::exchange(other.grid_voxels_, 0)),
      wide_(std::exchange(other.wide_, false)),
      arrays_(std::move(other.arrays_)) {}
VoxelRegionIndex& VoxelRegionIndex::operator=(VoxelRegionIndex&& other) noexcept {
  grid_voxels_ = std::exchange(other.grid_voxels_, 0);
  wide_ = std::exchange(other.wide_, false);
  arrays_ = std::move(other.arrays_);
  return *this;
}
VoxelRegionIndex::~VoxelRegionIndex() = default;

std::size_t VoxelRegionIndex::entries() const {
  return arrays_ ? arrays_->ids.size() : 0;
}

VoxelRegionIndex::VoxelRegionIndex(const std::vector<Region>& regions, std::size_t grid_voxels)
    : grid_voxels_(grid_voxels), arrays_(std::make_unique<Arrays>()) {
  VOXROAD_ASSERT(regions.size() < std::numeric_limits<std::uint32_t>::max(),
                 "too many regions for 32-bit region ids");
  std::size_t total = 0;
  for (const Region& r : regions)
    total += r.voxels.size();
  wide_ = total > std::numeric_limits<std::uint32_t>::max();
  if (wide_) {
    fillIndex(regions, grid_voxels, arrays_->offsets64, arrays_->ids);
  } else {
    fillIndex(regions, grid_voxels, arrays_->offsets32, arrays_->ids);
  }
}

namespace {

// Inserts the (voxel, id) pairs of `added` (sorted, ids above all present ones) at the end of
// their voxels' lists of the CSR `offsets`/`ids`, in place: from the last insertion point down, the
// lists above it move up by the number of pairs still to insert below, and the voxel's new ids
// follow its list. Touches only the lists and offsets above the first inserted voxel and allocates
// nothing while `ids` has the capacity.
template <typename Offset>
void insertEntriesInPlace(HugePageVector<Offset>& offsets, HugePageVector<std::uint32_t>& ids,
                          const std::vector<std::pair<std::uint32_t, std::uint32_t>>& added) {
  const std::size_t voxels = offsets.size() - 1;
  const std::size_t old_size = ids.size();
  ids.resize(old_size + added.size());
  // offsets[upper ..] are final; offsets[voxels] is the end of the last list.
  std::size_t shift = added.size(), tail_end = old_size, upper = voxels + 1;
  for (std::size_t j = added.size(); j > 0;) {
    const std::size_t v = added[j - 1].first;
    std::size_t first = j - 1;
    while (first > 0 && added[first - 1].first == v)
      --first;
    const std::size_t lo = offsets[v + 1];  // where the lists above v start now
    const auto at = [&](std::size_t i) { return ids.begin() + static_cast<std::ptrdiff_t>(i); };
    std::copy_backward(at(lo), at(tail_end), at(tail_end + shift));
    for (std::size_t u = v + 1; u < upper; ++u)
      offsets[u] = static_cast<Offset>(offsets[u] + shift);
    shift -= j - first;
    for (std::size_t k = first; k < j; ++k)
      ids[lo + shift + (k - first)] = added[k].second;
    tail_end = lo;
    upper = v + 1;
    j = first;
  }
}

}  // namespace

void VoxelRegionIndex::append(const std::vector<Region>& regions, std::size_t first_new) {
  VOXROAD_ASSERT(
      first_new <= regions.size() && regions.size() < std::numeric_limits<std::uint32_t>::max(),
      "append: region ids out of range");
  std::vector<std::pair<std::uint32_t, std::uint32_t>> added;
  for (std::size_t id = first_new; id < regions.size(); ++id) {
    for (const std::uint32_t v : regions[id].voxels) {
      VOXROAD_ASSERT(v < grid_voxels_, "region voxel outside the map");
      added.emplace_back(v, static_cast<std::uint32_t>(id));
    }
  }
  if (added.empty()) return;
  std::sort(added.begin(), added.end());
  if (!wide_ && arrays_->ids.size() + added.size() > std::numeric_limits<std::uint32_t>::max()) {
    arrays_->offsets64.assign(arrays_->offsets32.begin(),
                              arrays_->offsets32.end());  // the offsets outgrow 32 bits
    arrays_->offsets32 = HugePageVector<std::uint32_t>();
    wide_ = true;
  }
  if (wide_) {
    insertEntriesInPlace(arrays_->offsets64, arrays_->ids, added);
  } else {
    insertEntriesInPlace(arrays_->offsets32, arrays_->ids, added);
  }
}

VoxelRegionIndex::Span VoxelRegionIndex::regionsAt(std::size_t linear) const {
  VOXROAD_ASSERT(linear < grid_voxels_, "voxel index outside the indexed map");
  const std::size_t lo =
      wide_ ? static_cast<std::size_t>(arrays_->offsets64[linear]) : arrays_->offsets32[linear];
  const std::size_t hi = wide_ ? static_cast<std::size_t>(arrays_->offsets64[linear + 1])
                               : arrays_->offsets32[linear + 1];
  return Span{arrays_->ids.data() + lo, hi - lo};
}

std::size_t VoxelRegionIndex::memoryBytes() const {
  if (!arrays_) return 0;
  return arrays_->offsets32.size() * sizeof(std::uint32_t) +
         arrays_->offsets64.size() * sizeof(std::uint64_t) +
         arrays_->ids.size() * sizeof(std::uint32_t);
}

void GraphOptions::validate() const {
  if (!std::isfinite(min_overlap_radius_m) || min_overlap_radius_m < 0.0) {
    throwInputError("GraphOptions.min_overlap_radius_m must be finite and >= 0, got ",
                    min_overlap_radius_m);
  }
  if (threads < 1) throwInputError("GraphOptions.threads must be >= 1, got ", threads);
}

namespace {

// The confirmed edges of the candidate pairs (all, or those with a flagged end).
std::vector<RegionEdgeRecord> confirmedEdgesOf(const OccupancyGrid& grid,
                                               const std::vector<Region>& regions,
                                               const std::vector<std::uint8_t>* fresh,
                                               const GraphOptions& options, GraphStats* stats) {
  options.validate();
  const auto start = std::chrono::steady_clock::now();
  RegionPairs touching;
  const RegionPairs pairs = candidatePairs(grid, regions, options.threads, fresh,
                                           options.contact_edges ? &touching : nullptr);
  // The sweep's blocks (here) and the confirmation's (below) are freed; on a large map glibc
  // keeps them in the threads' arenas, resident under the edges and the contacts' merge
  // (0.015 m warehouse: the graph stage's peak was above the cover's without these calls).
  releaseFreeHeap();
  std::vector<RegionEdgeRecord> edges = confirmPairs(grid.frame(), regions, pairs, options);
  releaseFreeHeap();
  const std::vector<RegionEdgeRecord> contacts =
      confirmPairs(grid.frame(), regions, touching, options, PairTest::kContact);
  if (!contacts.empty()) {
    const std::size_t before = edges.size();
    edges.insert(edges.end(), contacts.begin(), contacts.end());
    std::inplace_merge(edges.begin(), edges.begin() + static_cast<std::ptrdiff_t>(before),
                       edges.end(), [](const RegionEdgeRecord& x, const RegionEdgeRecord& y) {
                         return x.u != y.u ? x.u < y.u : x.v < y.v;
                       });
  }
  if (stats) {
    stats->candidate_pairs = static_cast<std::int64_t>(pairs.size());
    stats->contact_candidates = static_cast<std::int64_t>(touching.size());
    stats->confirmed_edges = static_cast<std::int64_t>(edges.size());
    stats->contact_edges = static_cast<std::int64_t>(std::count_if(
        edges.begin(), edges.end(), [](const RegionEdgeRecord& e) { return e.edge.isContact(); }));
    stats->rejected_pairs =
        stats->candidate_pairs + stats->contact_candidates - stats->confirmed_edges;
    stats->graph_ms = msSince(start);
  }
  return edges;
}

}  // namespace

std::vector<RegionEdgeRecord> confirmedEdges(const OccupancyGrid& grid,
                                             const std::vector<Region>& regions,
                                             const GraphOptions& options, GraphStats* stats) {
  return confirmedEdgesOf(grid, regions, nullptr, options, stats);
}

std::vector<RegionEdgeRecord> confirmedEdgesTouching(const OccupancyGrid& grid,
                                                     const std::vector<Region>& regions,
                                                     const std::vector<std::uint8_t>& fresh,
                                                     const GraphOptions& options,
                                                     GraphStats* stats) {
  VOXROAD_ASSERT(fresh.size() == regions.size(), "one flag per region");
  return confirmedEdgesOf(grid, regions, &fresh, options, stats);
}

void appendEdgesOf(const VoxelFrame& frame, const std::vector<Region>& regions,
                   const VoxelRegionIndex& index, std::size_t first_new,
                   const GraphOptions& options, std::vector<RegionEdgeRecord>& edges,
                   GraphStats* stats) {
  appendEdgesOf(
      frame, regions, [&index](std::size_t v) { return index.regionsAt(v); }, first_new, options,
      edges, stats);
}

void appendEdgesOf(const VoxelFrame& frame, const std::vector<Region>& regions,
                   const std::function<VoxelRegionIndex::Span(std::size_t)>& regions_at,
                   std::size_t first_new, const GraphOptions& options,
                   std::vector<RegionEdgeRecord>& edges, GraphStats* stats) {
  options.validate();
  // Pairs (r, b), r < b, with b new, in increasing b and then in voxel order of b; with contact
  // edges, then the pairs of regions holding a face neighbour of b's voxels and none of them.
  RegionPairs pairs, touching;
  std::vector<std::size_t> seen(regions.size(), SIZE_MAX);
  for (std::size_t b = first_new; b < regions.size(); ++b) {
    for (std::uint32_t voxel : regions[b].voxels) {
      for (std::uint32_t r : regions_at(voxel)) {
        if (r == b || seen[r] == b) continue;
        seen[r] = b;
        if (r > b) continue;  // a later new region handles this pair
        pairs.emplace_back(r, static_cast<std::uint32_t>(b));
      }
    }
    if (!options.contact_edges) continue;
    for (std::uint32_t voxel : regions[b].voxels) {
      const Voxel at = frame.voxelOfIndex(voxel);
      for (int face = 0; face < 6; ++face) {
        const Voxel next = faceNeighbour(at, face);
        if (!frame.inside(next)) continue;
        for (std::uint32_t r : regions_at(frame.linearIndex(next))) {
          if (r == b || seen[r] == b) continue;
          seen[r] = b;
          if (r < b) touching.emplace_back(r, static_cast<std::uint32_t>(b));
        }
      }
    }
  }
  std::vector<RegionEdgeRecord> added = confirmPairs(frame, regions, pairs, options);
  const std::vector<RegionEdgeRecord> contacts =
      confirmPairs(frame, regions, touching, options, PairTest::kContact);
  added.insert(added.end(), contacts.begin(), contacts.end());
  if (stats) {
    stats->candidate_pairs += static_cast<std::int64_t>(pairs.size());
    stats->contact_candidates += static_cast<std::int64_t>(touching.size());
    stats->confirmed_edges += static_cast<std::int64_t>(added.size());
    stats->contact_edges += static_cast<std::int64_t>(std::count_if(
        added.begin(), added.end(), [](const RegionEdgeRecord& e) { return e.edge.isContact(); }));
    stats->rejected_pairs +=
        static_cast<std::int64_t>(pairs.size() + touching.size() - added.size());
  }
  // A merge from the back into the grown vector: the few new edges move the old ones once,
  // without the temporary copy of the whole list that std::inplace_merge makes.
  const auto byEnds = [](const RegionEdgeRecord& x, const RegionEdgeRecord& y) {
    return x.u != y.u ? x.u < y.u : x.v < y.v;
  };
  std::sort(added.begin(), added.end(), byEnds);
  std::size_t old_end = edges.size();
  std::size_t new_end = added.size();
  edges.resize(old_end + new_end);
  for (std::size_t out = edges.size(); new_end > 0;) {
    if (old_end > 0 && byEnds(added[new_end - 1], edges[old_end - 1])) {
      edges[--out] = edges[--old_end];
    } else {
      edges[--out] = added[--new_end];
    }
  }
}

RegionGraph makeRegionGraph(std::size_t region_count, const std::vector<RegionEdgeRecord>& edges) {
  RegionGraph graph;
  assignRegionGraph(region_count, edges, graph);
  return graph;
}

void assignRegionGraph(std::size_t region_count, const std::vector<RegionEdgeRecord>& edges,
                       RegionGraph& graph) {
  graph.clear();
  graph.m_vertices.resize(region_count);
  for (std::size_t i = 0; i < region_count; ++i)
    graph[i].region = static_cast<int>(i);
  // The edge vector of Boost's adjacency_list (EdgeList vecS) and each vertex's out-edge vector
  // are sized before the edges go in: growing them by doubling writes about twice their final
  // size in fresh memory, at a page fault per 4 KiB.
  graph.m_edges.reserve(edges.size());
  {
    std::vector<std::uint32_t> degree(region_count, 0);
    for (const RegionEdgeRecord& e : edges) {
      VOXROAD_ASSERT(e.u < e.v && e.v < region_count, "edge record out of range or not u < v");
      ++degree[e.u];
      ++degree[e.v];
    }
    for (std::size_t i = 0; i < region_count; ++i)
      graph.m_vertices[i].m_out_edges.reserve(degree[i]);
  }
  for (const RegionEdgeRecord& e : edges) {
    boost::add_edge(e.u, e.v, e.edge, graph);
  }
}

RegionGraph buildRegionGraph(const OccupancyGrid& grid, const std::vector<Region>& regions,
                             const GraphOptions& options, GraphStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  RegionGraph graph =
      makeRegionGraph(regions.size(), confirmedEdges(grid, regions, options, stats));
  if (stats) stats->graph_ms = msSince(start);
  return graph;
}

ComponentLabels connectedComponents(std::size_t region_count,
                                    const std::vector<RegionEdgeRecord>& edges) {
  // Each set's root is its smallest region, so numbering roots in increasing order gives
  // connectedComponents(graph)'s numbers.
  DisjointSets sets(region_count);
  for (const RegionEdgeRecord& e : edges)
    sets.unite(e.u, e.v);
  ComponentLabels out;
  out.component.resize(region_count);
  for (std::size_t i = 0; i < region_count; ++i) {
    const std::size_t root = sets.find(i);
    out.component[i] = root == i ? out.count++ : out.component[root];
  }
  return out;
}

ComponentLabels connectedComponents(const RegionGraph& graph) {
  ComponentLabels out;
  const std::size_t n = boost::num_vertices(graph);
  std::vector<int> raw(n, 0);
  boost::connected_components(graph, raw.data());
  // Renumber in order of the smallest region id, independent of Boost's traversal order.
  std::vector<int> remap(n, -1);
  out.component.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    int& id = remap[static_cast<std::size_t>(raw[i])];
    if (id < 0) id = out.count++;
    out.component[i] = id;
  }
  return out;
}

}  // namespace voxroad
