// `voxroad plan`: shortest paths through a roadmap's regions (docs/planning.md). Compiled only
// when the voxroad::ompl target exists.
#pragma once

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "voxroad/plan/roadmap_query.hpp"
#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad::cli {

/// `voxroad plan ROADMAP.vrm --from X Y Z --to X Y Z [--json FILE] [--time-limit S]
/// [--alternatives K]`. Also registers `voxroad bench plan` on `bench`.
void registerPlanCommands(CLI::App& app, CLI::App& bench, const GlobalOptions& global);

/// The planner options of `voxroad plan` without its flags: the library's defaults.
PlannerOptions commandPlannerOptions();

/// The query of `voxroad plan` from `from` (given to --from) to `to` (--to), solved or not.
/// @throws InputError for an end outside the map, occupied or in no region.
PlanResult checkedPlan(const Roadmap& rm, const Vec3& from, const Vec3& to,
                       const PlannerOptions& options, const QueryEngineOptions& engine = {});

/// Prints why there is no path and throws CLI::RuntimeError with kExitNoPath, unless `r` is
/// solved.
void requireSolved(const PlanResult& r);

/// `voxroad bench plan`: roadmap queries against OMPL planners and voxel A*, run in its module
/// (plan_bench.hpp).
void registerPlanBench(CLI::App& bench, const GlobalOptions& global);

}  // namespace voxroad::cli
