// `voxroad plan`: shortest paths through a roadmap's regions (docs/planning.md). Compiled only
// when the voxroad::ompl target exists.
#pragma once

#include <CLI/CLI.hpp>

#include "commands.hpp"

namespace voxroad::cli {

/// `voxroad plan ROADMAP.vrm --from X Y Z --to X Y Z [--json FILE] [--time-limit S]
/// [--alternatives K]`. Also registers `voxroad bench plan` on `bench`.
void registerPlanCommands(CLI::App& app, CLI::App& bench, const GlobalOptions& global);

/// `voxroad bench plan`: roadmap queries against OMPL planners and voxel A*, run in its module
/// (plan_bench.hpp).
void registerPlanBench(CLI::App& bench, const GlobalOptions& global);

}  // namespace voxroad::cli
