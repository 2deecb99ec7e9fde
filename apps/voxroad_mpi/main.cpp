// voxroad-mpi: `voxroad build` with the cover's tiles shared out over MPI ranks
// (docs/distributed.md).
//
//   mpirun -n K voxroad-mpi build MAP -o OUT.vrm [the options of voxroad build]
//
// Rank 0 reads and prepares the map as `voxroad build` does. When the cover starts it sends the
// prepared occupancy to every other rank, then hands out tiles, those with the most free voxels
// first, to whichever rank asks: a worker rank asks for as many tiles as it has threads, covers
// them and sends their regions back with its next request, while rank 0's own threads take tiles
// from the same queue. The regions are merged in the single-process build's tile order, so the
// roadmap is that build's, byte for byte. The graph, the bridges and the file are rank 0's. A
// rank that fails ends the job (it exits at once and mpirun stops the others) after naming
// itself and its tiles; the output is written only at the end, atomically.
#include <mpi.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "build_command.hpp"
#include "exit_codes.hpp"
#include "heap_pages.hpp"
#include "internal/run_on_threads.hpp"
#include "voxroad/cover/tile_bytes.hpp"
#include "voxroad/error.hpp"
#include "voxroad/grid/free_components.hpp"
#include "voxroad/grid/occupancy_bits.hpp"
#include "voxroad/version.hpp"

namespace voxroad::mpi {
namespace {

// Message tags (the prepared map goes to every rank by MPI_Bcast: empty when there is no cover
// to share).
constexpr int kTagRequest = 2;  // worker -> 0: a tile count wanted (int)
constexpr int kTagTiles = 3;    // 0 -> worker: tile ids (none: stop)
constexpr int kTagResult = 4;   // worker -> 0: covered tiles (encodeCoveredTiles), then a request
constexpr std::size_t kChunkBytes = std::size_t{1} << 30;

int worldRank() {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  return rank;
}

int worldSize() {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return size;
}

// Ends the job from a rank that cannot go on: the process exits at once with `code`, and
// mpirun, seeing a rank end without MPI_Finalize, stops the others and exits non-zero. Not
// MPI_Abort: Open MPI 4.1's abort path races inside mpirun (PMIx, the relayed help message),
// which crashed mpirun in 1 of 70 failing jobs here and hung it once in the tests
// (docs/distributed.md, *Failures*).
[[noreturn]] void endJob(int code) {
  std::fflush(stdout);
  std::fflush(stderr);
  std::_Exit(code);
}

[[noreturn]] void abortJob(const std::string& what) {
  std::fprintf(stderr, "voxroad-mpi: rank %d: error: %s\n", worldRank(), what.c_str());
  endJob(cli::kExitInternalError);
}

// Bytes of any length: their size, then chunks that an int count can give.
void sendBytes(const std::string& bytes, int dest, int tag) {
  const std::uint64_t size = bytes.size();
  MPI_Send(&size, 1, MPI_UINT64_T, dest, tag, MPI_COMM_WORLD);
  for (std::size_t at = 0; at < bytes.size(); at += kChunkBytes) {
    const std::size_t n = std::min(kChunkBytes, bytes.size() - at);
    MPI_Send(bytes.data() + at, static_cast<int>(n), MPI_BYTE, dest, tag, MPI_COMM_WORLD);
  }
}

std::string receiveBytes(int source, int tag) {
  std::uint64_t size = 0;
  MPI_Recv(&size, 1, MPI_UINT64_T, source, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  std::string bytes(static_cast<std::size_t>(size), '\0');
  for (std::size_t at = 0; at < bytes.size(); at += kChunkBytes) {
    const std::size_t n = std::min(kChunkBytes, bytes.size() - at);
    MPI_Recv(bytes.data() + at, static_cast<int>(n), MPI_BYTE, source, tag, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
  }
  return bytes;
}

// Bytes from rank 0 to every rank (MPI_Bcast, in chunks): `bytes` is rank 0's, and is filled in
// on the others.
void broadcastBytes(std::string& bytes) {
  std::uint64_t size = bytes.size();
  MPI_Bcast(&size, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  bytes.resize(static_cast<std::size_t>(size));
  for (std::size_t at = 0; at < bytes.size(); at += kChunkBytes) {
    const std::size_t n = std::min(kChunkBytes, bytes.size() - at);
    MPI_Bcast(bytes.data() + at, static_cast<int>(n), MPI_BYTE, 0, MPI_COMM_WORLD);
  }
}

// The prepared map as bytes: its frame, then its occupancy bits (packOccupancy).
std::string mapBytes(const OccupancyGrid& grid) {
  const VoxelFrame& f = grid.frame();
  const double header[7] = {static_cast<double>(f.dims().x()),
                            static_cast<double>(f.dims().y()),
                            static_cast<double>(f.dims().z()),
                            f.resolutionM(),
                            f.cornerM().x(),
                            f.cornerM().y(),
                            f.cornerM().z()};
  const std::uint8_t planar = f.isPlanar() ? 1 : 0;
  const std::vector<std::uint64_t> bits = packOccupancy(grid);
  std::string out(reinterpret_cast<const char*>(header), sizeof header);
  out.push_back(static_cast<char>(planar));
  out.append(reinterpret_cast<const char*>(bits.data()), bits.size() * sizeof(std::uint64_t));
  return out;
}

// The map of mapBytes, kept as bits (a worker makes the grid of one tile's window at a time).
OccupancyBits mapOfBytes(const std::string& bytes) {
  double header[7];
  VOXROAD_ASSERT(bytes.size() > sizeof header, "the map message has its header");
  std::copy(bytes.data(), bytes.data() + sizeof header, reinterpret_cast<char*>(header));
  VoxelFrame frame(
      Vec3i(static_cast<int>(header[0]), static_cast<int>(header[1]), static_cast<int>(header[2])),
      header[3], Vec3(header[4], header[5], header[6]));
  if (bytes[sizeof header] != 0) frame = frame.asPlanar();
  const std::size_t at = sizeof header + 1;
  std::vector<std::uint64_t> bits((bytes.size() - at) / sizeof(std::uint64_t));
  VOXROAD_ASSERT(at + bits.size() * sizeof(std::uint64_t) == bytes.size(), "whole words");
  std::copy(bytes.data() + at, bytes.data() + bytes.size(), reinterpret_cast<char*>(bits.data()));
  return OccupancyBits(frame, std::move(bits));
}

// Tests make a rank fail on one tile: VOXROAD_MPI_TEST_FAIL_TILE=N (docs/distributed.md).
void failIfAsked(const std::vector<int>& batch) {
  const char* tile = std::getenv("VOXROAD_MPI_TEST_FAIL_TILE");
  if (tile == nullptr) return;
  if (std::find(batch.begin(), batch.end(), std::atoi(tile)) != batch.end()) {
    throw std::runtime_error("failure asked for by VOXROAD_MPI_TEST_FAIL_TILE");
  }
}

// Covers a batch of `map` (rank 0's grid, or a worker's bits). A failure is thrown as
// std::runtime_error naming the batch's tiles; the rank's main thread ends the job with it
// (abortJob adds the rank).
template <class Map>
CoveredTiles coverBatch(const Map& map, const CoverOptions& options, const TileLayout& layout,
                        const std::vector<int>& batch) {
  CoveredTiles covered;
  covered.tiles = batch;
  try {
    failIfAsked(batch);
    covered.regions = coverTiles(map, options, layout, batch, &covered.stats);
  } catch (const std::exception& e) {
    std::string tiles;
    for (const int t : batch)
      tiles += (tiles.empty() ? "" : ", ") + std::to_string(t);
    throw std::runtime_error((batch.size() == 1 ? "tile " : "tiles ") + tiles + ": " + e.what());
  }
  return covered;
}

// Rank 0's side of the cover: the tile queue, its own threads' share, the workers' requests.
class Dispatcher {
 public:
  // `cover_threads`: the threads rank 0 covers its share of the tiles on.
  Dispatcher(int ranks, int cover_threads)
      : ranks_(ranks),
        cover_threads_(cover_threads),
        tiles_per_rank_(static_cast<std::size_t>(ranks)) {}

  std::vector<std::vector<Region>> cover(const OccupancyGrid& grid, const CoverOptions& options,
                                         const TileLayout& layout, const std::vector<int>& tiles,
                                         std::vector<CoverStats>* stats,
                                         const std::function<void(double)>& progress) {
    started_ = true;
    std::string map = mapBytes(grid);
    broadcastBytes(map);
    // The largest tiles first, as coverTiles starts them: the queue is taken from the back.
    for (const std::size_t k : largestTilesFirst(grid, layout, tiles))
      queue_.push_back(tiles[k]);
    std::reverse(queue_.begin(), queue_.end());
    slot_.assign(static_cast<std::size_t>(layout.count()), -1);
    for (std::size_t k = 0; k < tiles.size(); ++k)
      slot_[static_cast<std::size_t>(tiles[k])] = static_cast<int>(k);
    regions_.assign(tiles.size(), {});
    figures_.assign(tiles.size(), {});
    // Rank 0's threads each take one tile at a time from the queue.
    std::vector<std::thread> local;
    for (int t = 0; t < cover_threads_; ++t)
      local.emplace_back([&] { coverLocally(grid, options, layout); });
    try {
      serveWorkers(static_cast<int>(tiles.size()), progress);
    } catch (...) {
      fail(std::current_exception());
    }
    for (std::thread& t : local)
      t.join();
    if (failed_.load(std::memory_order_acquire)) std::rethrow_exception(error_);
    if (stats) *stats = std::move(figures_);
    if (progress) progress(1.0);
    return std::move(regions_);
  }

  // After the build: workers that never got a map (the build ended before a tiled cover) are
  // told that there is nothing to do.
  void release() {
    if (started_) return;
    std::string none;
    broadcastBytes(none);
  }

  // The tiles each rank covered; all rank 0's when the build had no tiles to share out.
  std::vector<int> tilesPerRank(int tiles) const {
    if (started_) return tiles_per_rank_;
    std::vector<int> counts(tiles_per_rank_.size(), 0);
    counts[0] = tiles;
    return counts;
  }

 private:
  // Answers the workers' requests (storing the tiles that come with them) until every tile is
  // in and every worker has been told to stop, or a local thread failed.
  void serveWorkers(int total, const std::function<void(double)>& progress) {
    int active = ranks_ - 1;
    while ((done_ < total || active > 0) && !failed_.load(std::memory_order_acquire)) {
      int waiting = 0;
      MPI_Status status;
      MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &waiting, &status);
      if (!waiting) {
        if (progress) progress(0.99 * done_ / std::max(1, total));
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        continue;
      }
      if (status.MPI_TAG == kTagResult) {
        store(decodeCoveredTiles(receiveBytes(status.MPI_SOURCE, kTagResult)), status.MPI_SOURCE);
      }
      int wanted = 0;
      MPI_Recv(&wanted, 1, MPI_INT, status.MPI_SOURCE, kTagRequest, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
      const std::vector<int> batch = take(wanted);
      MPI_Send(batch.data(), static_cast<int>(batch.size()), MPI_INT, status.MPI_SOURCE, kTagTiles,
               MPI_COMM_WORLD);
      if (batch.empty()) --active;
    }
  }

  // Keeps the first failure and empties the queue, so that the local threads stop.
  void fail(std::exception_ptr error) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!failed_.load(std::memory_order_relaxed)) {
      error_ = std::move(error);
      failed_.store(true, std::memory_order_release);
    }
    queue_.clear();
  }

  std::vector<int> take(int wanted) {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::vector<int> batch;
    while (wanted-- > 0 && !queue_.empty()) {
      batch.push_back(queue_.back());
      queue_.pop_back();
    }
    return batch;
  }

  void store(CoveredTiles covered, int rank) {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t i = 0; i < covered.tiles.size(); ++i) {
      const int k = slot_.at(static_cast<std::size_t>(covered.tiles[i]));
      VOXROAD_ASSERT(k >= 0, "a worker returned a tile it was not given");
      regions_[static_cast<std::size_t>(k)] = std::move(covered.regions[i]);
      figures_[static_cast<std::size_t>(k)] = covered.stats[i];
    }
    tiles_per_rank_[static_cast<std::size_t>(rank)] += static_cast<int>(covered.tiles.size());
    done_ += static_cast<int>(covered.tiles.size());
  }

  // One of rank 0's threads: one tile at a time from the queue until it is empty.
  void coverLocally(const OccupancyGrid& grid, CoverOptions options, const TileLayout& layout) {
    options.threads = 1;
    try {
      for (;;) {
        const std::vector<int> batch = take(1);
        if (batch.empty()) return;
        store(coverBatch(grid, options, layout, batch), 0);
      }
    } catch (...) {
      fail(std::current_exception());
    }
  }

  int ranks_;
  int cover_threads_;
  bool started_ = false;
  std::mutex mutex_;
  std::vector<int> queue_;
  std::vector<int> slot_;  // tile -> its index in the cover's list
  std::vector<std::vector<Region>> regions_;
  std::vector<CoverStats> figures_;
  std::vector<int> tiles_per_rank_;
  std::atomic<int> done_{0};
  std::atomic<bool> failed_{false};
  std::exception_ptr error_;  ///< the first failure (set before failed_)
};

// A worker rank: the prepared map (held as bits), then tiles until rank 0 has none left.
void work(const cli::BuildArgs& args) {
  std::string bytes;
  broadcastBytes(bytes);
  if (bytes.empty()) return;
  const OccupancyBits map = mapOfBytes(bytes);
  std::string().swap(bytes);
  CoverOptions options = cli::roadmapOptions(args.cover, args.threads).cover;
  const TileLayout layout(options, map.frame().dims());
  int wanted = std::max(1, options.threads);
  std::vector<int> batch;
  MPI_Send(&wanted, 1, MPI_INT, 0, kTagRequest, MPI_COMM_WORLD);
  for (;;) {
    MPI_Status status;
    MPI_Probe(0, kTagTiles, MPI_COMM_WORLD, &status);
    int count = 0;
    MPI_Get_count(&status, MPI_INT, &count);
    batch.assign(static_cast<std::size_t>(count), 0);
    MPI_Recv(batch.data(), count, MPI_INT, 0, kTagTiles, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (batch.empty()) return;
    sendBytes(encodeCoveredTiles(coverBatch(map, options, layout, batch)), 0, kTagResult);
    MPI_Send(&wanted, 1, MPI_INT, 0, kTagRequest, MPI_COMM_WORLD);
  }
}

int run(int argc, char** argv) {
  const int rank = worldRank();
  const int ranks = worldSize();
  CLI::App app{
      "voxroad-mpi: `voxroad build` with its tiles shared out over MPI ranks "
      "(mpirun -n K voxroad-mpi build MAP -o OUT.vrm ...; docs/distributed.md)"};
  app.set_version_flag("--version", std::string("voxroad-mpi ") + kVersion);
  app.require_subcommand(1);
  app.fallthrough();
  cli::GlobalOptions global;
  app.add_flag("-q,--quiet", global.quiet, "No progress on stderr");
  cli::BuildArgs args;
  CLI::App* build = app.add_subcommand("build", "Build a roadmap of a map (as voxroad build)");
  cli::addBuildOptions(*build, args);
  int rank0_threads = 0;
  build
      ->add_option("--rank0-threads", rank0_threads,
                   "Threads of rank 0 for all but its share of the tiles (inflation, graph, "
                   "bridges, figures; default: --threads). On one machine the other ranks "
                   "have ended once the cover is done: K ranks of T threads may give rank 0 "
                   "K x T (docs/distributed.md)")
      ->check(CLI::NonNegativeNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Every rank parsed the same command line; rank 0 says what is wrong.
    const int code = rank == 0 ? app.exit(e) : (e.get_exit_code() == 0 ? 0 : 1);
    return code == 0 ? cli::kExitOk : cli::kExitBadInput;
  }
  if (rank != 0) {
    try {
      work(args);
    } catch (const std::exception& e) {
      abortJob(e.what());
    }
    return cli::kExitOk;
  }
  Dispatcher dispatcher(ranks, resolveThreads(args.threads));
  if (rank0_threads > 0) args.threads = rank0_threads;
  cli::BuildHooks hooks;
  if (ranks > 1) {
    hooks.cover_tiles = [&dispatcher](const OccupancyGrid& grid, const CoverOptions& options,
                                      const TileLayout& layout, const std::vector<int>& tiles,
                                      std::vector<CoverStats>* stats,
                                      const std::function<void(double)>& progress) {
      return dispatcher.cover(grid, options, layout, tiles, stats, progress);
    };
  }
  hooks.summary = [&dispatcher, ranks](const RoadmapStats& stats) {
    std::string line = "ranks: " + std::to_string(ranks) + " (tiles per rank:";
    for (const int n : dispatcher.tilesPerRank(stats.cover.tiles))
      line += " " + std::to_string(n);
    return line + ")\n";
  };
  hooks.add_json = [&dispatcher, ranks](nlohmann::json& j, const RoadmapStats& stats) {
    j["ranks"] = ranks;
    j["tiles_per_rank"] = dispatcher.tilesPerRank(stats.cover.tiles);
  };
  try {
    cli::runBuild(args, global, nullptr, hooks);
  } catch (const InputError& e) {
    std::fprintf(stderr, "voxroad-mpi: error: %s\n", e.what());
    if (ranks > 1) endJob(cli::kExitBadInput);
    return cli::kExitBadInput;
  } catch (const std::exception& e) {
    abortJob(e.what());
  }
  dispatcher.release();
  return cli::kExitOk;
}

}  // namespace
}  // namespace voxroad::mpi

int main(int argc, char** argv) {
  // The tool's heap setup (heap_pages.hpp), before MPI allocates anything.
  voxroad::cli::adviseHugePagesForHeap(voxroad::cli::kAdvisedHeapBytes);
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  if (provided < MPI_THREAD_FUNNELED) {
    std::fprintf(stderr, "voxroad-mpi: error: the MPI library gives no MPI_THREAD_FUNNELED\n");
    voxroad::mpi::endJob(1);
  }
  const int code = voxroad::mpi::run(argc, argv);
  MPI_Finalize();
  return code;
}
