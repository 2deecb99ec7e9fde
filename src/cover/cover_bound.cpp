#include "voxroad/cover/cover_bound.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <limits>
#include <thread>

#include "internal/run_on_threads.hpp"
#include "voxroad/decomp/region.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

constexpr std::int64_t kMaxEntries = std::int64_t{1} << 30;
constexpr std::size_t kSeedsPerChunk = 512;

// The grids of one contiguous block of seeds, concatenated.
struct Chunk {
  std::vector<std::uint32_t> voxels;
  std::vector<std::uint32_t> sizes;
};

}  // namespace

CoverBound coverBound(const OccupancyGrid& grid, const DecompositionOptions& options, int threads,
                      const std::function<void(double)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  options.validate();
  if (threads < 0) throwInputError("coverBound: threads must be >= 0, got ", threads);
  if (grid.size() > std::numeric_limits<std::uint32_t>::max()) {
    throwInputError("coverBound: the grid has ", grid.size(),
                    " voxels, more than the supported 2^32 - 1");
  }
  if (threads == 0) threads = resolveThreads(0);
  DecompositionOptions grow = options;
  grow.remove_redundant = false;
  grow.compute_interior_point = false;

  std::vector<std::uint32_t> seeds;
  for (std::size_t v = 0; v < grid.size(); ++v) {
    if (grid.at(v) == kFree) seeds.push_back(static_cast<std::uint32_t>(v));
  }
  const std::size_t chunks = (seeds.size() + kSeedsPerChunk - 1) / kSeedsPerChunk;
  std::vector<Chunk> grown(chunks);
  // Per thread: how many grids hold each voxel, and whether some polytope holds its centre.
  std::vector<std::vector<std::uint32_t>> counts(static_cast<std::size_t>(threads));
  std::vector<std::vector<std::uint8_t>> centres(static_cast<std::size_t>(threads));
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<std::int64_t> entries{0};
  std::atomic<bool> too_large{false};
  runOnThreads(threads, [&](int thread) {
    try {
      std::vector<std::uint32_t>& count = counts[static_cast<std::size_t>(thread)];
      std::vector<std::uint8_t>& centre = centres[static_cast<std::size_t>(thread)];
      count.assign(grid.size(), 0);
      centre.assign(grid.size(), 0);
      ConvexGridScratch scratch;
      for (std::size_t c; !too_large && (c = next++) < chunks;) {
        Chunk& out = grown[c];
        const std::size_t end = std::min(seeds.size(), (c + 1) * kSeedsPerChunk);
        for (std::size_t i = c * kSeedsPerChunk; i < end; ++i) {
          const Region r = growRegion(grid, grid.voxelOfIndex(seeds[i]), grow, scratch);
          for (const std::uint32_t v : r.voxels)
            ++count[v];
          for (const std::uint32_t v : gridCentresInside(grid, r))
            centre[v] = 1;
          out.voxels.insert(out.voxels.end(), r.voxels.begin(), r.voxels.end());
          out.sizes.push_back(static_cast<std::uint32_t>(r.voxels.size()));
        }
        if ((entries += static_cast<std::int64_t>(out.voxels.size())) > kMaxEntries)
          too_large = true;
        ++done;
        if (thread == 0 && progress) progress(0.9 * static_cast<double>(done) / chunks);
      }
    } catch (...) {
      too_large = true;  // stops the other threads
      throw;
    }
  });
  if (too_large) {
    throwInputError("coverBound: the grids grown from the ", seeds.size(), " free voxels of this ",
                    grid.nx(), " x ", grid.ny(), " x ", grid.nz(),
                    " map hold more than 2^30 voxel entries; bound a smaller map or fewer "
                    "expansions");
  }

  CoverBound out;
  out.free_voxels = static_cast<std::int64_t>(seeds.size());
  out.seeds_grown = out.free_voxels;
  out.grid_voxel_entries = entries;
  // Voxel -> seeds whose grid holds it (CSR), filled in seed order.
  std::vector<std::uint64_t> start(grid.size() + 1, 0);
  std::int64_t centre_count = 0;
  for (std::size_t v = 0; v < grid.size(); ++v) {
    std::uint64_t n = 0;
    std::uint8_t c = 0;
    for (std::size_t t = 0; t < counts.size(); ++t) {
      n += counts[t][v];
      c |= centres[t][v];
    }
    start[v + 1] = start[v] + n;
    centre_count += c;
  }
  centres.clear();
  std::vector<std::uint32_t> holders(start.back());
  {
    std::vector<std::uint64_t> fill(start.begin(), start.end() - 1);
    std::uint32_t seed = 0;
    for (Chunk& c : grown) {
      std::size_t k = 0;
      for (const std::uint32_t size : c.sizes) {
        for (std::uint32_t j = 0; j < size; ++j)
          holders[fill[c.voxels[k++]]++] = seed;
        ++seed;
      }
      c = Chunk{};  // release as we go
    }
  }
  if (progress) progress(0.95);
  for (const std::uint32_t v : seeds) {
    out.single_grid_voxels += start[v + 1] - start[v] == 1 ? 1 : 0;
  }
  // Greedy packing: voxels held by the fewest grids first (ties by index).
  std::vector<std::uint32_t> order = seeds;
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return start[a + 1] - start[a] < start[b + 1] - start[b];
  });
  std::vector<std::uint8_t> seed_used(seeds.size(), 0);
  for (const std::uint32_t v : order) {
    const bool free_of_used =
        std::none_of(holders.begin() + static_cast<std::ptrdiff_t>(start[v]),
                     holders.begin() + static_cast<std::ptrdiff_t>(start[v + 1]),
                     [&](std::uint32_t s) { return seed_used[s] != 0; });
    if (!free_of_used) continue;
    out.packing.push_back(v);
    for (std::uint64_t k = start[v]; k < start[v + 1]; ++k)
      seed_used[holders[k]] = 1;
  }
  out.region_lower_bound = static_cast<std::int64_t>(out.packing.size());
  out.max_centre_coverage =
      seeds.empty() ? 1.0 : static_cast<double>(centre_count) / static_cast<double>(seeds.size());
  out.bound_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (progress) progress(1.0);
  return out;
}

}  // namespace voxroad
