// Parts of the tool with heavy libraries, as modules that it loads only when a command needs
// one: the optional map readers (OctoMap, point clouds, meshes) and `voxroad bench plan` (OMPL).
// Linked into the tool, PCL and the VTK libraries it brings took about 46 ms of every command's
// start, OctoMap and assimp about 12 ms more, OMPL about 11 ms (docs/architecture.md).
//
// A module is a shared object next to the tool (build tree) or in <libdir>/voxroad (install)
// that exports one entry point with C linkage. Both sides are built from this header with the
// same compiler, so the entry point passes C++ objects; it never lets an exception out.
#pragma once

#include <exception>
#include <stdexcept>
#include <string>

#include "voxroad/error.hpp"
#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad::cli {

/// What an entry point reports when its work throws.
struct ModuleError {
  bool input_error = false;  ///< an InputError (bad file or option), else another exception
  std::string message;
};

/// A reader's entry point: reads `path` with `options` into `grid`; false, with `error` filled,
/// if the reader threw.
template <class Options>
using ReaderEntry = bool (*)(const std::string& path, const Options& options, OccupancyGrid& grid,
                             ModuleError& error);

/// A command's entry point: runs it with `args`; false, with `error` filled, if it threw.
template <class... Args>
using ModuleEntry = bool (*)(const Args&... args, ModuleError& error);

/// The body of an entry point: runs `work`, turning an exception into `error`.
template <class Work>
bool runInModule(ModuleError& error, Work&& work) noexcept {
  try {
    work();
    return true;
  } catch (const InputError& e) {
    error = {true, e.what()};
  } catch (const std::exception& e) {
    error = {false, e.what()};
  } catch (...) {
    error = {false, "unknown exception"};
  }
  return false;
}

/// The entry point `symbol` of module `file` (loaded once, kept for the process).
/// @throws InputError naming the module when it is not found, cannot be loaded or lacks the
/// symbol.
void* moduleEntry(const std::string& file, const char* symbol);

/// Throws what an entry point reported: an InputError again as one, anything else as a
/// std::runtime_error with the same message.
[[noreturn]] inline void rethrow(const ModuleError& error) {
  if (error.input_error) throw InputError(error.message);
  throw std::runtime_error(error.message);
}

/// Calls a reader through its module: the result, or the reader's exception again.
template <class Options>
OccupancyGrid readThroughModule(const std::string& file, const char* symbol,
                                const std::string& path, const Options& options) {
  const auto entry = reinterpret_cast<ReaderEntry<Options>>(moduleEntry(file, symbol));
  OccupancyGrid grid;
  ModuleError error;
  if (!entry(path, options, grid, error)) rethrow(error);
  return grid;
}

/// Runs a command through its module's entry point of type Entry (a ModuleEntry, named by the
/// caller so that the arguments are checked against it), or throws its exception again.
template <class Entry, class... Args>
void runThroughModule(const std::string& file, const char* symbol, const Args&... args) {
  const auto entry = reinterpret_cast<Entry>(moduleEntry(file, symbol));
  ModuleError error;
  if (!entry(args..., error)) rethrow(error);
}

}  // namespace voxroad::cli
