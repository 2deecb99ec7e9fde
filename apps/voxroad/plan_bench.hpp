// `voxroad bench plan`: its options, parsed by the tool, and its body, which runs in the module
// voxroad_plan_bench_module.so (plan_bench.cpp, tool_modules.hpp), the only part of the tool
// that needs OMPL.
#pragma once

#include <string>
#include <vector>

#include "commands.hpp"
#include "map_input.hpp"
#include "tool_modules.hpp"
#include "voxroad/plan/roadmap_query.hpp"

namespace voxroad::cli {

/// The options of `voxroad bench plan`.
struct PlanBenchArgs {
  std::vector<std::string> maps;
  int queries = 20;
  std::vector<double> budgets_s{0.1};
  std::string json;
  std::string ompl_log;
  int ompl_log_runs = 10;
  double prm_construction_s = 1.0;
  double robot_radius_m = 0.0;
  std::vector<std::string> planners;  ///< empty: all
  int alternatives = PlannerOptions{}.alternatives;
  int short_search_expansions = PlannerOptions{}.short_search_expansions;
  double heuristic_weight = PlannerOptions{}.heuristic_weight;
  bool exact_search = false;
  bool forward_only = false;
  bool in_regions = false;
  MapArgs map;
};

/// The names --planners accepts.
inline const std::vector<std::string>& plannerKeys() {
  static const std::vector<std::string> keys = {"voxroad",  "rrt_connect", "rrt_star",
                                                "prm_star", "bit_star",    "voxel_astar"};
  return keys;
}

/// Runs `voxroad bench plan` (in the module).
/// @throws InputError for a bad map or option.
void runPlanBench(const PlanBenchArgs& args, const GlobalOptions& global);

/// The module's entry point, which runs runPlanBench.
using PlanBenchEntry = ModuleEntry<PlanBenchArgs, GlobalOptions>;
inline constexpr const char* kPlanBenchEntry = "voxroad_run_plan_bench_v1";

}  // namespace voxroad::cli
