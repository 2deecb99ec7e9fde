#include "guarded_read.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "voxroad/error.hpp"

namespace voxroad::cli {

namespace {

// What the child sends: a status byte, then the grid and the notes, or the message.
enum : std::uint8_t { kGrid = 1, kInputError = 2, kOtherError = 3, kOutOfMemory = 4 };

struct GridHeader {
  std::int32_t nx, ny, nz;
  double resolution_m;
  double corner_m[3];
};

bool writeAll(int fd, const void* data, std::size_t size) {
  const auto* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

void sendMessage(int fd, std::uint8_t status, const std::string& message) {
  writeAll(fd, &status, 1);
  writeAll(fd, message.data(), message.size());
}

// The child's side: read, send, exit without running the parent's atexit handlers.
[[noreturn]] void runChild(int fd, const std::function<OccupancyGrid()>& read,
                           std::uint64_t address_limit, const std::vector<std::string>* notes) {
  const std::size_t notes_before = notes ? notes->size() : 0;  // sent: the ones `read` adds
  const rlimit limit{address_limit, address_limit};
  ::setrlimit(RLIMIT_AS, &limit);
  try {
    const OccupancyGrid grid = read();
    const GridHeader h{grid.nx(),
                       grid.ny(),
                       grid.nz(),
                       grid.resolutionM(),
                       {grid.cornerM().x(), grid.cornerM().y(), grid.cornerM().z()}};
    const std::uint8_t status = kGrid;
    writeAll(fd, &status, 1);
    writeAll(fd, &h, sizeof h);
    writeAll(fd, grid.cells().data(), grid.cells().size());
    const std::size_t first = notes ? notes_before : 0;
    const auto count = static_cast<std::uint32_t>(notes ? notes->size() - first : 0);
    writeAll(fd, &count, sizeof count);
    for (std::uint32_t i = 0; i < count; ++i) {
      const std::string& note = (*notes)[first + i];
      const auto size = static_cast<std::uint32_t>(note.size());
      writeAll(fd, &size, sizeof size);
      writeAll(fd, note.data(), size);
    }
  } catch (const InputError& e) {
    sendMessage(fd, kInputError, e.what());
  } catch (const std::bad_alloc&) {
    sendMessage(fd, kOutOfMemory, "");
  } catch (const std::exception& e) {
    sendMessage(fd, kOtherError, e.what());
  } catch (...) {
    sendMessage(fd, kOtherError, "unknown exception");
  }
  ::close(fd);
  ::_exit(0);
}

// Virtual memory the process holds now (bytes), from /proc/self/statm; 0 if unknown.
std::uint64_t currentAddressSpace() {
  std::ifstream statm("/proc/self/statm");
  std::uint64_t pages = 0;
  if (!(statm >> pages)) return 0;
  return pages * static_cast<std::uint64_t>(::sysconf(_SC_PAGESIZE));
}

std::uint64_t defaultMemoryBytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return std::uint64_t{8} << 30;
  return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page) / 4 * 3;
}

// Receives the notes after a grid into `notes` (if not null); false if the answer ends early.
template <typename Receive>
bool receiveNotes(Receive& receive, std::vector<std::string>* notes) {
  // A note longer than this is not something a reader says; the answer is then corrupt.
  constexpr std::uint32_t kMaxNoteBytes = 1 << 20;
  std::uint32_t count = 0;
  if (receive(reinterpret_cast<char*>(&count), sizeof count) != sizeof count) return false;
  for (std::uint32_t i = 0; i < count; ++i) {
    std::uint32_t size = 0;
    if (receive(reinterpret_cast<char*>(&size), sizeof size) != sizeof size) return false;
    if (size > kMaxNoteBytes) return false;
    std::string note(size, '\0');
    if (receive(note.data(), size) != size) return false;
    if (notes) notes->push_back(std::move(note));
  }
  return true;
}

}  // namespace

OccupancyGrid readInChild(const std::string& what, const std::function<OccupancyGrid()>& read,
                          const ReadLimits& limits, const std::string& time_flag,
                          const std::string& memory_flag, std::vector<std::string>* notes) {
  const std::uint64_t budget = limits.memory_bytes > 0 ? limits.memory_bytes : defaultMemoryBytes();
  // The child starts with the parent's mappings (all of them count against the limit).
  const std::uint64_t address_limit = currentAddressSpace() + budget;
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  std::fflush(nullptr);  // no buffered output written twice
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::close(fds[0]);
    runChild(fds[1], read, address_limit, notes);
  }
  ::close(fds[1]);
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(limits.time_limit_s));
  bool timed_out = false;
  // Reads up to `size` bytes (fewer only at the end of the child's answer or on time-out).
  const auto receive = [&](char* data, std::size_t size) {
    std::size_t got = 0;
    while (got < size && !timed_out) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                            deadline - std::chrono::steady_clock::now())
                            .count();
      if (left <= 0) {
        timed_out = true;
        break;
      }
      pollfd p{fds[0], POLLIN, 0};
      const int ready = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 1000)));
      if (ready <= 0) continue;
      const ssize_t n = ::read(fds[0], data + got, size - got);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      got += static_cast<std::size_t>(n);
    }
    return got;
  };
  std::uint8_t kind = 0;
  GridHeader h{};
  std::optional<OccupancyGrid> grid;
  std::string message;
  bool complete = false;
  if (receive(reinterpret_cast<char*>(&kind), 1) == 1) {
    if (kind == kGrid) {
      if (receive(reinterpret_cast<char*>(&h), sizeof h) == sizeof h) {
        grid.emplace(h.nx, h.ny, h.nz, h.resolution_m,
                     Vec3(h.corner_m[0], h.corner_m[1], h.corner_m[2]));
        std::vector<std::uint8_t>& cells = grid->cells();
        complete = receive(reinterpret_cast<char*>(cells.data()), cells.size()) == cells.size() &&
                   receiveNotes(receive, notes);
      }
    } else {
      char chunk[4096];
      for (std::size_t n; (n = receive(chunk, sizeof chunk)) > 0;)
        message.append(chunk, n);
      complete = !timed_out;
    }
  }
  ::close(fds[0]);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    throwInputError(what, ": the reader did not finish within ", limits.time_limit_s, " s (",
                    time_flag, "); the file may be malformed");
  }
  char gib[32];
  std::snprintf(gib, sizeof gib, "%.2f", static_cast<double>(budget) / (1 << 30));
  const std::string memory_hint = std::string(gib) + " GiB (" + memory_flag + ")";
  if (!complete) {
    if (WIFSIGNALED(status)) {
      throwInputError(what, ": the reader was stopped by signal ", WTERMSIG(status),
                      " (memory limit ", memory_hint, "); the file may be malformed");
    }
    throwInputError(what, ": the reader ended without a complete answer");
  }
  if (kind == kInputError) throw InputError(message);
  if (kind == kOutOfMemory) {
    throwInputError(what, ": the reader ran out of memory (limit ", memory_hint,
                    "); the file may be malformed or need a coarser resolution");
  }
  if (kind != kGrid) throw std::runtime_error(message);
  return std::move(*grid);
}

}  // namespace voxroad::cli
