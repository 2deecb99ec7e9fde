// Subcommands of the voxroad tool; each registers itself on the top-level CLI11 app.
#pragma once

#include <CLI/CLI.hpp>

namespace voxroad::cli {

/// Global flags shared by all subcommands.
struct GlobalOptions {
  bool quiet = false;
};

/// `voxroad corridor` and `voxroad bench corridor`.
void registerCorridorCommands(CLI::App& app, CLI::App& bench, const GlobalOptions& global);

/// `voxroad build`, `info`, `locate`, `reachable` and `voxroad bench cover`.
void registerRoadmapCommands(CLI::App& app, CLI::App& bench, const GlobalOptions& global);

/// `voxroad bench scale`.
void registerScaleBench(CLI::App& bench, const GlobalOptions& global);

}  // namespace voxroad::cli
