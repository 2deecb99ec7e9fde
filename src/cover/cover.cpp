#include "voxroad/cover/cover.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>

#include "internal/bit_array.hpp"
#include "internal/huge_page_allocator.hpp"
#include "internal/run_on_threads.hpp"
#include "voxroad/error.hpp"
#include "voxroad/grid/distance_transform.hpp"
#include "voxroad/grid/free_components.hpp"
#include "voxroad/grid/occupancy_bits.hpp"

namespace voxroad {

SeedingStrategy parseSeedingStrategy(const std::string& name) {
  if (name == "max_clearance") return SeedingStrategy::kMaxClearance;
  if (name == "scan_order") return SeedingStrategy::kScanOrder;
  throwInputError("seeding strategy: unknown value '", name,
                  "' (expected max_clearance or scan_order)");
}

const char* toString(SeedingStrategy strategy) {
  switch (strategy) {
    case SeedingStrategy::kMaxClearance:
      return "max_clearance";
    case SeedingStrategy::kScanOrder:
      return "scan_order";
  }
  return "unknown";
}

const char* toString(CoverStatus status) {
  switch (status) {
    case CoverStatus::kComplete:
      return "complete";
    case CoverStatus::kNoFreeSpace:
      return "no_free_space";
  }
  return "unknown";
}

void CoverOptions::validate() const {
  try {
    decomposition.validate();
  } catch (const InputError& e) {
    throwInputError("CoverOptions.decomposition: ", e.what());
  }
  if (seeding != SeedingStrategy::kMaxClearance && seeding != SeedingStrategy::kScanOrder) {
    throwInputError("CoverOptions.seeding: unknown value ", static_cast<int>(seeding));
  }
  if (!(centre_coverage_goal > 0.0 && centre_coverage_goal <= 1.0)) {
    throwInputError("CoverOptions.centre_coverage_goal: must be in (0, 1], got ",
                    centre_coverage_goal);
  }
  if (legacy_max_expansions < 0) {
    throwInputError("CoverOptions.legacy_max_expansions: must be >= 0, got ",
                    legacy_max_expansions);
  }
  if (centre_repair_expansions < 0) {
    throwInputError("CoverOptions.centre_repair_expansions: must be >= 0, got ",
                    centre_repair_expansions);
  }
  if (threads < 0 || threads > 4096) {
    throwInputError("CoverOptions.threads: must be in [0, 4096], got ", threads);
  }
  if (tile_voxels < 0) {
    throwInputError("CoverOptions.tile_voxels: must be >= 0 (0: automatic), got ", tile_voxels);
  }
}

bool CoverOptions::sameResultAs(const CoverOptions& o) const {
  const DecompositionOptions &a = decomposition, &b = o.decomposition;
  return a.mode == b.mode && a.max_expansions == b.max_expansions &&
         a.remove_redundant == b.remove_redundant &&
         a.compute_interior_point == b.compute_interior_point && seeding == o.seeding &&
         prune_redundant == o.prune_redundant && legacy_candidates == o.legacy_candidates &&
         legacy_max_expansions == o.legacy_max_expansions &&
         centre_coverage_goal == o.centre_coverage_goal && centre_repair == o.centre_repair &&
         centre_repair_expansions == o.centre_repair_expansions && tile_voxels == o.tile_voxels;
}

int resolveTileVoxels(const CoverOptions& options, const Vec3i& dims) {
  const int largest = dims.maxCoeff();
  if (options.tile_voxels > 0) return std::min(options.tile_voxels, largest);
  std::int64_t voxels = 1;
  for (int k = 0; k < 3 && voxels <= kUntiledMaxVoxels; ++k)
    voxels *= dims[k];
  if (voxels <= kUntiledMaxVoxels) return largest;
  const int side = dims.minCoeff() <= kAutoThinSideVoxels ? kAutoThinTileVoxels : kAutoTileVoxels;
  return std::min(side, largest);
}

int tileHaloVoxels(const CoverOptions& options) {
  std::int64_t n = std::max(options.decomposition.max_expansions, options.centre_repair_expansions);
  if (options.legacy_candidates) n = std::max<std::int64_t>(n, options.legacy_max_expansions);
  // Each face gets at most ceil(n / 6) layers; the rules read one layer beyond a face.
  return static_cast<int>(std::min<std::int64_t>((n + 5) / 6 + 2, 1 << 30));
}

namespace {

constexpr std::uint8_t kCentreCovered = 1;
constexpr std::uint8_t kSeeded = 2;

// A grown region and the voxels of its grid whose centre its polytope contains (a candidate's
// grid is kept until the selection, so this is most of the cover's memory after the grids
// themselves).
struct Candidate {
  Region region;
  VoxelRuns centres;  // gridCentresInside: a subset of region.voxels

  // f(v) for every grid voxel v whose centre is inside, in increasing order.
  template <class F>
  void forEachCentre(F&& f) const {
    for (const std::uint32_t v : centres)
      f(v);
  }
  // Whether the polytope contains the centre of grid voxel v (false if v is not in the grid).
  bool containsCentre(std::uint32_t v) const { return centres.contains(v); }
};

// Runs job(i) for i in [0, n) on a fixed set of threads (the caller included). Persistent so
// that the many small batches of the cover do not pay for thread creation.
class WorkerPool {
 public:
  explicit WorkerPool(int threads) {
    for (int t = 1; t < threads; ++t)
      workers_.emplace_back([this, t] { workerLoop(t); });
  }
  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& w : workers_)
      w.join();
  }
  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  // job(i, thread) for every i in [0, n); rethrows the first exception of a job.
  void run(int n, const std::function<void(int, int)>& job) {
    if (workers_.empty() || n <= 1) {
      for (int i = 0; i < n; ++i)
        job(i, 0);
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      job_ = &job;
      n_ = n;
      next_.store(0);
      busy_.store(static_cast<int>(workers_.size()));
      error_ = nullptr;
      ++generation_;
    }
    wake_.notify_all();
    work(0);
    for (int spin = 0; spin < kSpins && busy_.load(std::memory_order_acquire) != 0; ++spin)
      pauseCpu();
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return busy_ == 0; });
    job_ = nullptr;
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void work(int thread) {
    for (int i = next_.fetch_add(1); i < n_; i = next_.fetch_add(1)) {
      try {
        (*job_)(i, thread);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!error_) error_ = std::current_exception();
      }
    }
  }
  void workerLoop(int thread) {
    std::uint64_t seen = 0;
    for (;;) {
      for (int spin = 0; spin < kSpins && generation_.load(std::memory_order_acquire) == seen;
           ++spin)
        pauseCpu();
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
      }
      work(thread);
      std::lock_guard<std::mutex> lock(mutex_);
      if (--busy_ == 0) done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(int, int)>* job_ = nullptr;
  int n_ = 0;
  std::atomic<int> next_{0};
  // A batch of the cover takes tens of microseconds, less than waking a blocked thread on the
  // benchmark VM: both sides spin for a while (about half a millisecond) before they block.
  static constexpr int kSpins = 20000;
  static void pauseCpu() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
  std::atomic<int> busy_{0};
  std::atomic<std::uint64_t> generation_{0};
  bool stop_ = false;
  std::exception_ptr error_;
};

// Free voxels in seeding order.
std::vector<std::uint32_t> seedingOrder(const OccupancyGrid& grid, SeedingStrategy strategy,
                                        int threads) {
  std::vector<std::uint32_t> order;
  const std::vector<std::uint8_t>& cells = grid.cells();
  if (strategy == SeedingStrategy::kScanOrder) {
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (cells[i] == kFree) order.push_back(static_cast<std::uint32_t>(i));
    }
    return order;
  }
  // Squared clearances are small integers (or +inf without obstacles): a stable counting sort
  // by decreasing key keeps ties in linear-index order without a comparison sort.
  const std::vector<float> d2 = squaredDistanceTransformVoxels(grid, threads);
  constexpr float kMaxCountingKey = 1 << 22;
  float max_key = 0.0f;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (cells[i] == kFree && std::isfinite(d2[i])) max_key = std::max(max_key, d2[i]);
  }
  auto key = [&](std::size_t i) -> std::uint32_t {
    return std::isfinite(d2[i]) ? static_cast<std::uint32_t>(d2[i])
                                : static_cast<std::uint32_t>(max_key) + 1;
  };
  if (max_key < kMaxCountingKey) {
    const std::uint32_t buckets = static_cast<std::uint32_t>(max_key) + 2;
    std::vector<std::uint32_t> start(buckets + 1, 0);
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (cells[i] == kFree) ++start[buckets - 1 - key(i) + 1];
    }
    for (std::uint32_t b = 0; b < buckets; ++b)
      start[b + 1] += start[b];
    order.resize(start[buckets]);
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (cells[i] == kFree) order[start[buckets - 1 - key(i)]++] = static_cast<std::uint32_t>(i);
    }
    return order;
  }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> keyed;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (cells[i] == kFree) keyed.emplace_back(key(i), static_cast<std::uint32_t>(i));
  }
  std::sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  for (const auto& k : keyed)
    order.push_back(k.second);
  return order;
}

void growCandidate(const OccupancyGrid& grid, std::uint32_t seed,
                   const DecompositionOptions& options, ConvexGridScratch& scratch,
                   Candidate& out) {
  out.region = growRegion(grid, grid.voxelOfIndex(seed), options, scratch);
  // Only the raw rows are used until the kept regions are finished; releasing the copy at once
  // lets the next candidates reuse its memory.
  out.region.polytope = HPolytope();
  out.centres = gridCentresInside(grid, out.region);
}

// Chooses a subset of the accepted regions whose grids still contain every free voxel and
// whose polytopes contain at least `required_centres` centres (at most `coverable`, the
// centres that some accepted polytope contains). Greedy set cover: the region adding the most
// new grid voxels plus new centres (centres only while more are required) first, ties to the
// earlier region; then a reverse-deletion pass drops selected regions that are not needed for
// either. Returns the selected indices in selection order.
std::vector<std::size_t> selectCover(const std::deque<Candidate>& accepted, std::size_t voxels,
                                     std::int64_t free_voxels, std::int64_t coverable,
                                     std::int64_t required_centres,
                                     const std::vector<std::uint8_t>& outside) {
  required_centres = std::min(required_centres, coverable);
  // Bits of the voxels whose grid voxel, and whose centre, the selection holds; voxels outside
  // the core being covered count as held from the start.
  std::vector<std::uint64_t> grid_done((voxels + 63) / 64, 0), centre_done(grid_done.size(), 0);
  for (std::size_t v = 0; v < outside.size(); ++v) {
    if (outside[v]) {
      setBit(grid_done, v);
      setBit(centre_done, v);
    }
  }
  std::int64_t grid_left = free_voxels, centres_have = 0;
  bool centres_count = centres_have < required_centres;
  // Lazy greedy: the heap holds an upper bound of each region's gain (gains only fall), and
  // the region on top is recounted; it is chosen if its gain still reaches its key, which makes
  // it the largest gain, ties to the smaller index, else it goes back with the recounted gain.
  // The gain is the new grid voxels plus, while centres count, the new centres, counted a word
  // of bits at a time over the runs of the grid and of the centres. A recount reads only the
  // runs that still counted at the previous one (alive[r], copied at r's first recount and
  // compacted at every later one), so each run is dropped once; once centres no longer count
  // (they never count again), the centre runs go. (Other ways of counting, measured:
  // docs/cover.md, *Findings*.)
  struct AliveRuns {
    std::vector<VoxelRuns::Run> grid, centres;
  };
  const std::size_t n = accepted.size();
  std::vector<AliveRuns> alive(n);
  std::vector<std::uint8_t> listed(n, 0);
  const auto clearIn = [](const std::vector<std::uint64_t>& bits, const VoxelRuns::Run& run) {
    return static_cast<std::int64_t>(countClearBits(bits, run.first, run.end() - 1));
  };
  // Sums clearIn over `runs`, dropping the runs with none clear.
  const auto gainOf = [&](std::vector<VoxelRuns::Run>& runs,
                          const std::vector<std::uint64_t>& bits) {
    std::int64_t gain = 0;
    std::size_t w = 0;
    for (const VoxelRuns::Run& run : runs) {
      const std::int64_t g = clearIn(bits, run);
      runs[w] = run;
      w += g > 0 ? 1 : 0;
      gain += g;
    }
    runs.resize(w);
    return gain;
  };
  const auto recount = [&](std::size_t r) {
    AliveRuns& a = alive[r];
    const bool first = !listed[r];
    if (first) {
      listed[r] = 1;
      a.grid = accepted[r].region.voxels.runs();
      if (centres_count) a.centres = accepted[r].centres.runs();
    }
    if (!centres_count) std::vector<VoxelRuns::Run>().swap(a.centres);
    const std::int64_t gain = gainOf(a.grid, grid_done) + gainOf(a.centres, centre_done);
    if (first) {
      a.grid.shrink_to_fit();
      a.centres.shrink_to_fit();
    }
    return gain;
  };
  std::vector<std::pair<std::int64_t, std::int64_t>> heap;
  heap.reserve(n);
  for (std::size_t r = 0; r < n; ++r) {
    const Candidate& c = accepted[r];
    const std::int64_t bound = static_cast<std::int64_t>(c.region.voxels.size()) +
                               (centres_count ? static_cast<std::int64_t>(c.centres.size()) : 0);
    heap.emplace_back(bound, -static_cast<std::int64_t>(r));
  }
  std::make_heap(heap.begin(), heap.end());
  std::vector<std::size_t> selected;
  while (!heap.empty() && (grid_left > 0 || centres_have < required_centres)) {
    // Once enough centres are in, gains drop to their grid part; the keys stay upper bounds.
    centres_count = centres_have < required_centres;
    std::pop_heap(heap.begin(), heap.end());
    const auto top = heap.back();
    heap.pop_back();
    const std::size_t r = static_cast<std::size_t>(-top.second);
    const std::int64_t gain = recount(r);
    if (gain > 0 && gain < top.first) {
      heap.emplace_back(gain, top.second);
      std::push_heap(heap.begin(), heap.end());
      continue;
    }
    if (gain > 0) {
      selected.push_back(r);
      for (const VoxelRuns::Run& run : alive[r].grid)
        grid_left -=
            static_cast<std::int64_t>(setBitsCountingClear(grid_done, run.first, run.end() - 1));
      for (const VoxelRuns::Run& run : alive[r].centres)
        centres_have +=
            static_cast<std::int64_t>(setBitsCountingClear(centre_done, run.first, run.end() - 1));
    }
    alive[r] = AliveRuns();
  }
  std::vector<AliveRuns>().swap(alive);
  // Reverse deletion over the selection's own voxel counts (huge pages: fresh memory costs a
  // page fault per 4 KiB page, about 12 us on the benchmark VM).
  HugePageVector<std::uint32_t> per_voxel(2 * voxels, 0);
  std::uint32_t* const grid_count = per_voxel.data();
  std::uint32_t* const centre_count = per_voxel.data() + voxels;
  for (std::size_t r : selected) {
    const Candidate& c = accepted[r];
    c.region.voxels.forEachRun([&](std::uint32_t first, std::uint32_t count) {
      for (std::uint32_t k = 0; k < count; ++k)
        ++grid_count[first + k];
    });
    c.forEachCentre([&](std::uint32_t v) { ++centre_count[v]; });
  }
  // The greedy stops marking centres once they no longer count: recount what the selection holds.
  const auto counts = [&outside](std::uint32_t v) { return outside.empty() || !outside[v]; };
  centres_have = 0;
  for (std::size_t v = 0; v < voxels; ++v)
    centres_have += centre_count[v] > 0 && counts(static_cast<std::uint32_t>(v)) ? 1 : 0;
  std::vector<char> keep(selected.size(), 1);
  for (std::size_t i = selected.size(); i-- > 0;) {
    const Candidate& c = accepted[selected[i]];
    if (!std::all_of(c.region.voxels.begin(), c.region.voxels.end(),
                     [&](std::uint32_t v) { return grid_count[v] >= 2 || !counts(v); })) {
      continue;
    }
    std::int64_t lost = 0;
    c.forEachCentre([&](std::uint32_t v) { lost += centre_count[v] == 1 && counts(v) ? 1 : 0; });
    if (centres_have - lost < required_centres) continue;
    keep[i] = 0;
    centres_have -= lost;
    for (std::uint32_t v : c.region.voxels)
      --grid_count[v];
    c.forEachCentre([&](std::uint32_t v) { --centre_count[v]; });
  }
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < selected.size(); ++i) {
    if (keep[i]) kept.push_back(selected[i]);
  }
  return kept;
}

}  // namespace

namespace {

// The LPs that the candidates' growth skipped, with the caller's options: irredundant rows
// and the interior ball (or the seed's centre) on the map of `frame`.
void finishRegions(WorkerPool& pool, const DecompositionOptions& options, const VoxelFrame& frame,
                   std::vector<Region>& regions) {
  pool.run(static_cast<int>(regions.size()), [&](int i, int) {
    Region& r = regions[static_cast<std::size_t>(i)];
    r.polytope = options.remove_redundant ? r.polytope_raw.removeRedundant() : r.polytope_raw;
    if (options.compute_interior_point) {
      const ChebyshevBall ball = interiorBall(r.polytope, frame);
      r.interior_point_m = ball.centre;
      r.inscribed_radius_m = ball.radius_m;
    } else {
      r.interior_point_m = frame.centreOf(r.seed);
      r.inscribed_radius_m = 0.0;
    }
  });
}

// The figures of `regions` over `s.free_voxels` free voxels of a map of `voxels` voxels (those
// not marked in `outside`, when given), with `centres` of them centre-covered: grid coverage and
// its curve, centre coverage, the mean constraints.
void regionFigures(const std::vector<Region>& regions, std::size_t voxels,
                   const std::vector<std::uint8_t>& outside, std::int64_t centres, CoverStats& s) {
  const std::vector<double>& fractions = coverCurveFractions();
  s.regions_at_grid_coverage.assign(fractions.size(), -1);
  // A bit per voxel, set for the covered voxels and, from the start, for those outside: a run's
  // newly covered voxels are its clear bits.
  std::vector<std::uint64_t> grid_covered((voxels + 63) / 64, 0);
  for (std::size_t v = 0; v < outside.size(); ++v) {
    if (outside[v]) setBit(grid_covered, v);
  }
  std::int64_t covered = 0;
  std::size_t next = 0;
  double raw_rows = 0.0, rows = 0.0;
  for (std::size_t r = 0; r < regions.size(); ++r) {
    regions[r].voxels.forEachRun([&](std::uint32_t first, std::uint32_t count) {
      VOXROAD_ASSERT(first + std::uint64_t{count} <= voxels, "a grid voxel outside the map");
      covered += static_cast<std::int64_t>(
          setBitsCountingClear(grid_covered, first, first + std::uint64_t{count} - 1));
    });
    while (next < fractions.size() &&
           static_cast<double>(covered) >= fractions[next] * static_cast<double>(s.free_voxels)) {
      s.regions_at_grid_coverage[next++] = static_cast<int>(r) + 1;
    }
    raw_rows += regions[r].rawConstraints();
    rows += regions[r].irredundantConstraints();
  }
  if (s.free_voxels > 0) {
    s.grid_coverage = static_cast<double>(covered) / static_cast<double>(s.free_voxels);
    s.centre_coverage = static_cast<double>(centres) / static_cast<double>(s.free_voxels);
  }
  if (!regions.empty()) {
    s.mean_raw_constraints = raw_rows / static_cast<double>(regions.size());
    s.mean_irredundant_constraints = rows / static_cast<double>(regions.size());
  }
}

// The cover of `grid`'s free voxels in `core` (all of them when empty): seeds only there, and
// only their grid and centre coverage counts. With `finish`, the kept regions get their
// irredundant rows and interior balls; else their polytope is left empty.
std::vector<Region> coverGrid(const OccupancyGrid& grid, const CoverOptions& options,
                              const std::optional<VoxelBox>& core, bool finish, CoverStats* stats,
                              const std::function<void(double)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const int threads = resolveThreads(options.threads);
  std::vector<std::uint32_t> order = seedingOrder(grid, options.seeding, threads);
  std::vector<std::uint8_t> outside;
  if (core) {
    outside.assign(grid.size(), 1);
    for (int z = core->lo.z; z <= core->hi.z; ++z) {
      for (int y = core->lo.y; y <= core->hi.y; ++y) {
        const std::size_t row = grid.linearIndex(core->lo.x, y, z);
        std::fill_n(outside.begin() + static_cast<std::ptrdiff_t>(row), core->hi.x - core->lo.x + 1,
                    std::uint8_t{0});
      }
    }
    order.erase(std::remove_if(order.begin(), order.end(),
                               [&](std::uint32_t v) { return outside[v] != 0; }),
                order.end());
  }

  // Candidates are grown without the per-region LPs; they are done for the kept regions only.
  DecompositionOptions grow_options = options.decomposition;
  grow_options.remove_redundant = false;
  grow_options.compute_interior_point = false;

  WorkerPool pool(threads);
  std::vector<ConvexGridScratch> scratch(static_cast<std::size_t>(pool.threads()));
  // Speculative batches: the next `batch` seeds that are open now are grown in parallel and then
  // accepted in order while still open, which is exactly the sequential greedy (coverage only
  // grows, so no voxel between two batch seeds can reopen); only growth work is wasted.
  const std::size_t batch = pool.threads() == 1 ? 1 : static_cast<std::size_t>(4 * pool.threads());
  std::vector<std::uint8_t> state(grid.size(), 0);
  // A deque: growing it never moves (and so never touches fresh memory for) earlier candidates.
  std::deque<Candidate> accepted;
  std::vector<Candidate> pending(batch), pending_legacy(batch);
  DecompositionOptions legacy_options = grow_options;
  legacy_options.mode = ExpansionMode::kLegacy;
  legacy_options.max_expansions = options.legacy_max_expansions;
  std::vector<std::uint32_t> seeds;
  int grown = 0;
  double last_progress = 0.0;
  std::size_t pos = 0;
  for (;;) {
    seeds.clear();
    while (pos < order.size() && seeds.size() < batch) {
      const std::uint32_t v = order[pos++];
      if (state[v] == 0) seeds.push_back(v);
    }
    if (seeds.empty()) break;
    pool.run(static_cast<int>(seeds.size()), [&](int i, int thread) {
      const std::size_t k = static_cast<std::size_t>(i);
      ConvexGridScratch& own = scratch[static_cast<std::size_t>(thread)];
      growCandidate(grid, seeds[k], grow_options, own, pending[k]);
      if (options.legacy_candidates)
        growCandidate(grid, seeds[k], legacy_options, own, pending_legacy[k]);
    });
    grown += static_cast<int>(seeds.size()) * (options.legacy_candidates ? 2 : 1);
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      if (state[seeds[i]] != 0) continue;
      // The seed is grid-covered by its own region even if its centre is outside the polytope.
      state[seeds[i]] |= kSeeded;
      pending[i].forEachCentre([&](std::uint32_t v) { state[v] |= kCentreCovered; });
      accepted.push_back(std::move(pending[i]));
      if (options.legacy_candidates) {
        // Legacy polytopes often contain centres the shape-aware ones cut off; the selection
        // below keeps whichever of the two pays.
        Candidate& c = pending_legacy[i];
        c.forEachCentre([&](std::uint32_t v) { state[v] |= kCentreCovered; });
        accepted.push_back(std::move(c));
      }
    }
    if (progress) {
      const double f = 0.9 * static_cast<double>(pos) / static_cast<double>(order.size());
      if (f - last_progress >= 0.01) {
        progress(f);
        last_progress = f;
      }
    }
  }

  if (options.centre_repair) {
    // Centres still outside every polytope are seeds whose own region's later attempts
    // chamfered them off. A region grown from the seed with fewer attempts (always fewer than
    // the walk's, which would regrow the same region) is chamfered less and contains it;
    // halving the attempts ends at 0, the voxel's own box.
    DecompositionOptions repair_options = grow_options;
    repair_options.max_expansions =
        std::min(options.centre_repair_expansions, std::max(0, grow_options.max_expansions - 1));
    std::vector<std::uint32_t> open;
    for (const std::uint32_t v : order) {
      if (!(state[v] & kCentreCovered)) open.push_back(v);
    }
    // A repair depends on the map only, so a batch of open centres is repaired in parallel and
    // accepted in order, skipping centres an earlier acceptance covered: exactly the
    // sequential result.
    std::vector<std::uint32_t> targets;
    std::vector<Candidate> found(batch);
    std::vector<int> tries(batch);
    for (std::size_t next = 0; next < open.size();) {
      targets.clear();
      while (next < open.size() && targets.size() < batch) {
        const std::uint32_t v = open[next++];
        if (!(state[v] & kCentreCovered)) targets.push_back(v);
      }
      pool.run(static_cast<int>(targets.size()), [&](int i, int thread) {
        const auto k = static_cast<std::size_t>(i);
        DecompositionOptions o = repair_options;
        for (tries[k] = 1;; ++tries[k], o.max_expansions /= 2) {
          growCandidate(grid, targets[k], o, scratch[static_cast<std::size_t>(thread)], found[k]);
          if (found[k].containsCentre(targets[k]) || o.max_expansions == 0) break;
        }
        VOXROAD_ASSERT(found[k].containsCentre(targets[k]),
                       "a region of no attempt is the voxel's own box, which contains its centre");
      });
      for (std::size_t k = 0; k < targets.size(); ++k) {
        grown += tries[k];
        if (state[targets[k]] & kCentreCovered) continue;
        found[k].forEachCentre([&](std::uint32_t u) { state[u] |= kCentreCovered; });
        accepted.push_back(std::move(found[k]));
      }
    }
  }

  std::vector<std::size_t> chosen;
  if (options.prune_redundant) {
    const std::int64_t free_voxels = static_cast<std::int64_t>(order.size());
    const std::int64_t required = static_cast<std::int64_t>(
        std::ceil(options.centre_coverage_goal * static_cast<double>(free_voxels) - 1e-9));
    std::int64_t coverable = 0;  // centres inside some accepted polytope
    for (const std::uint32_t v : order)
      coverable += (state[v] & kCentreCovered) ? 1 : 0;
    chosen = selectCover(accepted, grid.size(), free_voxels, coverable, required, outside);
  } else {
    for (std::size_t i = 0; i < accepted.size(); ++i)
      chosen.push_back(i);
  }
  std::vector<Region> regions;
  regions.reserve(chosen.size());
  std::vector<std::uint8_t> centre_covered(grid.size(), 0);
  for (std::size_t i : chosen) {
    accepted[i].forEachCentre([&](std::uint32_t v) { centre_covered[v] = 1; });
    regions.push_back(std::move(accepted[i].region));
  }
  if (progress) progress(0.95);

  if (finish) finishRegions(pool, options.decomposition, grid.frame(), regions);

  if (stats) {
    CoverStats s;
    s.free_voxels = static_cast<std::int64_t>(order.size());
    s.status = order.empty() ? CoverStatus::kNoFreeSpace : CoverStatus::kComplete;
    s.regions = static_cast<int>(regions.size());
    s.candidates_grown = grown;
    s.regions_pruned = static_cast<int>(accepted.size() - regions.size());
    std::int64_t centres = 0;
    for (std::size_t v = 0; v < centre_covered.size(); ++v)
      centres += centre_covered[v] && (outside.empty() || !outside[v]) ? 1 : 0;
    regionFigures(regions, grid.size(), outside, centres, s);
    s.cover_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    *stats = std::move(s);
  }
  if (progress) progress(1.0);
  return regions;
}

// The grid of `box` of `grid` (a 2D map stays one).
OccupancyGrid cropGrid(const OccupancyGrid& grid, const VoxelBox& box) {
  const Vec3i dims(box.hi.x - box.lo.x + 1, box.hi.y - box.lo.y + 1, box.hi.z - box.lo.z + 1);
  OccupancyGrid out(dims.x(), dims.y(), dims.z(), grid.resolutionM(),
                    grid.frame().minCornerOf(box.lo));
  for (int z = 0; z < dims.z(); ++z) {
    for (int y = 0; y < dims.y(); ++y) {
      const std::size_t from = grid.linearIndex(box.lo.x, box.lo.y + y, box.lo.z + z);
      const std::size_t to = out.linearIndex(0, y, z);
      for (int x = 0; x < dims.x(); ++x)
        out.set(to + static_cast<std::size_t>(x), grid.at(from + static_cast<std::size_t>(x)));
    }
  }
  if (grid.frame().isPlanar()) out.markPlanar();
  return out;
}
OccupancyGrid cropGrid(const OccupancyBits& bits, const VoxelBox& box) {
  return bits.crop(box);
}

std::int64_t freeVoxelsIn(const OccupancyGrid& grid, const VoxelBox& box) {
  std::int64_t free = 0;
  for (int z = box.lo.z; z <= box.hi.z; ++z)
    for (int y = box.lo.y; y <= box.hi.y; ++y) {
      const std::size_t row = grid.linearIndex(box.lo.x, y, z);
      for (int x = 0; x <= box.hi.x - box.lo.x; ++x)
        free += grid.at(row + static_cast<std::size_t>(x)) == kFree ? 1 : 0;
    }
  return free;
}
std::int64_t freeVoxelsIn(const OccupancyBits& bits, const VoxelBox& box) {
  return static_cast<std::int64_t>(bits.countFree(box));
}

// A region grown on the crop of a map at `offset` as grown on the map of `frame`: the same
// voxels and shape, moved; its raw rows rebuilt from the shape in the map's frame, so they are
// the rows the expansion makes there.
Region moveRegion(Region r, const OccupancyGrid& crop, const VoxelFrame& frame,
                  const Voxel& offset) {
  const auto move = [&](const Voxel& v) {
    return Voxel{v.x + offset.x, v.y + offset.y, v.z + offset.z};
  };
  r.seed = move(r.seed);
  r.box = VoxelBox{move(r.box.lo), move(r.box.hi)};
  // A run of the crop may go on from one of its rows to the next: each row's part is moved.
  VoxelRuns moved;
  r.voxels.forEachRowPart(crop.nx(), [&](std::uint32_t first, std::uint32_t count) {
    moved.appendRun(static_cast<std::uint32_t>(frame.linearIndex(move(crop.voxelOfIndex(first)))),
                    count);
    return true;
  });
  moved.shrink_to_fit();
  r.voxels = std::move(moved);
  VOXROAD_ASSERT(r.shape.has_value(), "a grown region has a shape");
  for (std::size_t e = 0; e < r.shape->chamfers.size(); ++e) {
    RegionShape::Chamfer& c = r.shape->chamfers[e];
    if (c.slope == 0) continue;
    const int off[3] = {offset.x, offset.y, offset.z};
    for (int k = 0; k < 2; ++k)
      c.anchor[static_cast<std::size_t>(k)] += off[chamferAxis(static_cast<int>(e), k)];
  }
  r.polytope_raw = rawPolytopeOf(frame, r.box, *r.shape);
  return r;
}

}  // namespace

TileLayout::TileLayout(const CoverOptions& options, const Vec3i& dims) : dims_(dims) {
  options.validate();
  if (dims.minCoeff() <= 0) {
    throwInputError("TileLayout: the map's sides must be positive, got ", dims.x(), " x ", dims.y(),
                    " x ", dims.z());
  }
  tile_voxels_ = resolveTileVoxels(options, dims);
  // Tiles smaller than a region's reach only repeat their halos' work.
  constexpr std::int64_t kMaxTiles = std::int64_t{1} << 22;
  std::int64_t total = 1;
  for (int k = 0; k < 3; ++k) {
    tiles_[k] =
        static_cast<int>((static_cast<std::int64_t>(dims[k]) + tile_voxels_ - 1) / tile_voxels_);
    total = std::min(total * tiles_[k], kMaxTiles + 1);
  }
  if (total > kMaxTiles) {
    throwInputError("CoverOptions.tile_voxels: ", tile_voxels_,
                    " makes more than 2^22 tiles of this map");
  }
  halo_voxels_ = total == 1 ? 0 : tileHaloVoxels(options);
}

VoxelBox TileLayout::core(int tile) const {
  VOXROAD_ASSERT(tile >= 0 && tile < count(), "tile out of range");
  const int at[3] = {tile % tiles_.x(), (tile / tiles_.x()) % tiles_.y(),
                     tile / (tiles_.x() * tiles_.y())};
  int lo[3], hi[3];
  for (int k = 0; k < 3; ++k) {
    lo[k] = coreStart(k, at[k]);
    hi[k] = coreStart(k, at[k] + 1) - 1;
  }
  return VoxelBox{Voxel{lo[0], lo[1], lo[2]}, Voxel{hi[0], hi[1], hi[2]}};
}

VoxelBox TileLayout::window(int tile) const {
  const VoxelBox c = core(tile);
  const int h = halo_voxels_;
  const auto upTo = [&](int k, int v) {
    return static_cast<int>(std::min<std::int64_t>(dims_[k] - 1, std::int64_t{v} + h));
  };
  return VoxelBox{Voxel{std::max(0, c.lo.x - h), std::max(0, c.lo.y - h), std::max(0, c.lo.z - h)},
                  Voxel{upTo(0, c.hi.x), upTo(1, c.hi.y), upTo(2, c.hi.z)}};
}

namespace {

void checkGridSize(std::size_t voxels) {
  if (voxels > std::numeric_limits<std::uint32_t>::max()) {
    throwInputError("coverFreeSpace: the grid has ", voxels,
                    " voxels, more than the supported 2^32 - 1");
  }
}

// Tile `tile` of a layout of several: covered on the crop of its window of `map` (a grid or its
// bits) on one thread, the regions moved into the map and finished there.
template <class Map>
std::vector<Region> coverOneOfTiles(const Map& map, const CoverOptions& options,
                                    const TileLayout& layout, int tile, CoverStats* stats) {
  CoverOptions tile_options = options;
  tile_options.threads = 1;
  const VoxelBox window = layout.window(tile), core = layout.core(tile);
  const auto inWindow = [&](const Voxel& v) {
    return Voxel{v.x - window.lo.x, v.y - window.lo.y, v.z - window.lo.z};
  };
  const OccupancyGrid crop = cropGrid(map, window);
  std::vector<Region> regions = coverGrid(
      crop, tile_options, VoxelBox{inWindow(core.lo), inWindow(core.hi)}, false, stats, {});
  for (Region& r : regions)
    r = moveRegion(std::move(r), crop, map.frame(), window.lo);
  WorkerPool one(1);
  finishRegions(one, options.decomposition, map.frame(), regions);
  return regions;
}

template <class Map>
std::vector<std::size_t> largestFirst(const Map& map, const TileLayout& layout,
                                      const std::vector<int>& tiles, int threads) {
  std::vector<std::pair<std::int64_t, std::size_t>> order(tiles.size());
  runEach(threads, tiles.size(), [&](std::size_t k) {
    order[k] = {-freeVoxelsIn(map, layout.core(tiles[k])), k};
  });
  std::sort(order.begin(), order.end());
  std::vector<std::size_t> positions(tiles.size());
  for (std::size_t k = 0; k < order.size(); ++k)
    positions[k] = order[k].second;
  return positions;
}

// The untiled cover of the whole map.
std::vector<Region> coverWhole(const OccupancyGrid& grid, const CoverOptions& options,
                               CoverStats* stats, const std::function<void(double)>& progress) {
  return coverGrid(grid, options, std::nullopt, true, stats, progress);
}
std::vector<Region> coverWhole(const OccupancyBits& bits, const CoverOptions& options,
                               CoverStats* stats, const std::function<void(double)>& progress) {
  const OccupancyGrid grid = unpackOccupancy(bits.frame(), bits.words());
  return coverGrid(grid, options, std::nullopt, true, stats, progress);
}

template <class Map>
std::vector<std::vector<Region>> coverTilesOf(const Map& map, const CoverOptions& options,
                                              const TileLayout& layout,
                                              const std::vector<int>& tiles,
                                              std::vector<CoverStats>* stats,
                                              const std::function<void(double)>& progress) {
  options.validate();
  checkGridSize(map.size());
  if (!(layout == TileLayout(options, map.frame().dims()))) {
    throwInputError("coverTiles: the tile layout is not that of this grid and these options");
  }
  std::vector<std::uint8_t> seen(static_cast<std::size_t>(layout.count()), 0);
  for (const int t : tiles) {
    if (t < 0 || t >= layout.count() || seen[static_cast<std::size_t>(t)]++) {
      throwInputError("coverTiles: tile ", t, " is not a tile of the layout's ", layout.count(),
                      " or is listed twice");
    }
  }
  std::vector<std::vector<Region>> out(tiles.size());
  std::vector<CoverStats> figures(tiles.size());
  if (layout.count() == 1) {
    if (!tiles.empty()) out[0] = coverWhole(map, options, &figures[0], progress);
  } else {
    // Each tile on one thread, the tiles on all of them, the largest first (the last tiles to
    // start are then the small ones, and no thread waits long for the others). The calling
    // thread reports the progress between its tiles.
    const int threads = resolveThreads(options.threads);
    const std::vector<std::size_t> order = largestFirst(map, layout, tiles, threads);
    WorkerPool pool(threads);
    std::atomic<int> done{0};
    const int count = static_cast<int>(tiles.size());
    pool.run(count, [&](int i, int thread) {
      const std::size_t k = order[static_cast<std::size_t>(i)];
      out[k] = coverOneOfTiles(map, options, layout, tiles[k], &figures[k]);
      const int finished = ++done;
      if (thread == 0 && progress) progress(0.99 * static_cast<double>(finished) / count);
    });
  }
  for (CoverStats& f : figures)
    f.tile_voxels = layout.tileVoxels();
  if (stats) *stats = std::move(figures);
  if (progress) progress(1.0);
  return out;
}

}  // namespace

std::vector<std::size_t> largestTilesFirst(const OccupancyGrid& grid, const TileLayout& layout,
                                           const std::vector<int>& tiles) {
  return largestFirst(grid, layout, tiles, 1);
}

std::vector<std::vector<Region>> coverTiles(const OccupancyGrid& grid, const CoverOptions& options,
                                            const TileLayout& layout, const std::vector<int>& tiles,
                                            std::vector<CoverStats>* stats,
                                            const std::function<void(double)>& progress) {
  return coverTilesOf(grid, options, layout, tiles, stats, progress);
}

std::vector<std::vector<Region>> coverTiles(const OccupancyBits& bits, const CoverOptions& options,
                                            const TileLayout& layout, const std::vector<int>& tiles,
                                            std::vector<CoverStats>* stats,
                                            const std::function<void(double)>& progress) {
  return coverTilesOf(bits, options, layout, tiles, stats, progress);
}

std::vector<Region> coverFreeSpace(const OccupancyGrid& grid, const CoverOptions& options,
                                   CoverStats* stats, const std::function<void(double)>& progress,
                                   const TileCoverer& cover_tiles) {
  options.validate();
  checkGridSize(grid.size());
  const auto t0 = std::chrono::steady_clock::now();
  const TileLayout layout(options, grid.frame().dims());
  std::vector<int> all(static_cast<std::size_t>(layout.count()));
  for (int t = 0; t < layout.count(); ++t)
    all[static_cast<std::size_t>(t)] = t;
  std::vector<CoverStats> tile_stats;
  // One tile is the untiled cover: nothing to share out, and its figures are all its own.
  std::vector<std::vector<Region>> per_tile =
      cover_tiles && layout.count() > 1
          ? cover_tiles(grid, options, layout, all, &tile_stats, progress)
          : coverTiles(grid, options, layout, all, &tile_stats, progress);
  VOXROAD_ASSERT(per_tile.size() == all.size() && tile_stats.size() == all.size(),
                 "a tile coverer returns every tile and its figures");
  if (layout.count() == 1) {
    if (stats) *stats = std::move(tile_stats[0]);
    return std::move(per_tile[0]);
  }
  std::size_t total = 0;
  for (const std::vector<Region>& part : per_tile)
    total += part.size();
  std::vector<Region> regions;
  regions.reserve(total);
  for (std::vector<Region>& part : per_tile) {
    for (Region& r : part)
      regions.push_back(std::move(r));
    std::vector<Region>().swap(part);  // the moved-from regions go now, not at the end
  }
  if (stats) {
    CoverStats s;
    s.tiles = layout.count();
    s.tile_voxels = layout.tileVoxels();
    for (const CoverStats& t : tile_stats) {
      s.free_voxels += t.free_voxels;
      s.candidates_grown += t.candidates_grown;
      s.regions_pruned += t.regions_pruned;
    }
    s.regions = static_cast<int>(regions.size());
    s.status = s.free_voxels == 0 ? CoverStatus::kNoFreeSpace : CoverStatus::kComplete;
    // A tile counts the centres of its core that its regions' polytopes contain.
    std::int64_t centres = 0;
    for (const CoverStats& t : tile_stats)
      centres += std::llround(t.centre_coverage * static_cast<double>(t.free_voxels));
    regionFigures(regions, grid.size(), {}, centres, s);
    s.cover_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    *stats = std::move(s);
  }
  return regions;
}

}  // namespace voxroad
