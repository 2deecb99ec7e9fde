// `voxroad plan` (and `voxroad bench plan`, plan_bench.cpp).
#include "plan_commands.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "exit_codes.hpp"
#include "json_output.hpp"
#include "map_input.hpp"
#include "number_checks.hpp"
#include "plan_bench.hpp"
#include "roadmap_points.hpp"
#include "tool_modules.hpp"
#include "voxroad/error.hpp"
#include "voxroad/io/path_csv.hpp"
#include "voxroad/plan/roadmap_query.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"

namespace voxroad::cli {

namespace {

using nlohmann::json;

struct PlanArgs {
  std::string path;
  std::vector<double> from;
  std::vector<double> to;
  std::string json;
  std::string csv;
  double time_limit_s = commandPlannerOptions().time_limit_s;
  int alternatives = commandPlannerOptions().alternatives;
  double heuristic_weight = commandPlannerOptions().heuristic_weight;
  bool in_regions = false;
};

json pointsJson(const Roadmap& rm, const std::vector<Vec3>& points) {
  json out = json::array();
  for (const Vec3& p : points) {
    if (rm.isPlanar()) {
      out.push_back({p.x(), p.y()});
    } else {
      out.push_back({p.x(), p.y(), p.z()});
    }
  }
  return out;
}

json resultJson(const Roadmap& rm, const PlanResult& r) {
  return {{"status", toString(r.status)},
          {"waypoints", pointsJson(rm, r.waypoints)},
          {"regions", r.regions},
          {"region_path", pointsJson(rm, r.region_path)},
          {"region_path_regions", r.region_path_regions},
          {"length_m", r.length_m},
          {"region_path_length_m", r.region_path_length_m},
          {"unrefined_length_m", r.unrefined_length_m},
          {"sequences_tried", r.sequences_tried},
          {"refine_sweeps", r.refine_sweeps},
          {"locate_ms", r.locate_ms},
          {"search_ms", r.search_ms},
          {"refine_ms", r.refine_ms},
          {"validate_ms", r.validate_ms},
          {"straighten_ms", r.straighten_ms},
          {"total_ms", r.total_ms},
          {"message", r.message}};
}

}  // namespace

PlannerOptions commandPlannerOptions() {
  return PlannerOptions{};
}

PlanResult checkedPlan(const Roadmap& rm, const Vec3& from, const Vec3& to,
                       const PlannerOptions& options) {
  const RoadmapQuery query(rm);
  PlanResult r = query.plan(from, to, options);
  const std::string bad_end = endFailureMessage(rm, r, from, to, "--from", "--to");
  if (!bad_end.empty()) throw InputError(bad_end);
  return r;
}

void requireSolved(const PlanResult& r) {
  if (r.status == PlanStatus::kSolved) return;
  std::cout << "no path: " << toString(r.status) << " (" << r.message << ")\n";
  throw CLI::RuntimeError(kExitNoPath);
}

#ifdef VOXROAD_HAVE_OMPL
void registerPlanBench(CLI::App& bench, const GlobalOptions& global) {
  auto a = std::make_shared<PlanBenchArgs>();
  a->map.crop_margin_voxels = 5;
  CLI::App* bp = bench.add_subcommand(
      "plan", "Roadmap queries vs OMPL RRTConnect / RRT* / PRM* / BIT* and voxel A*");
  bp->add_option("--maps", a->maps,
                 "Map files or folders of map files (.3dmap with .3dmap.3dscen, .nrrd, ...)")
      ->required();
  addMapReadOptions(*bp, a->map);
  bp->add_option("--queries", a->queries,
                 "Queries per map (N MovingAI scenarios evenly spaced over the file)")
      ->capture_default_str()
      ->check(positive());
  bp->add_option("--budget-s", a->budgets_s, "Time budgets of the OMPL planners (s)")
      ->delimiter(',')
      ->capture_default_str()
      ->check(positive());
  bp->add_option("--robot-radius", a->robot_radius_m, "Robot sphere radius (m)")
      ->capture_default_str()
      ->check(nonNegative());
  bp->add_option("--planners", a->planners,
                 "Methods to run (default: all): voxroad, rrt_connect, rrt_star, prm_star, "
                 "bit_star, voxel_astar")
      ->delimiter(',')
      ->check(CLI::IsMember(plannerKeys()));
  bp->add_option("--alternatives", a->alternatives,
                 "voxroad: re-searches with refined transition points")
      ->capture_default_str()
      ->check(nonNegative());
  bp->add_option("--heuristic-weight", a->heuristic_weight,
                 "voxroad: weight >= 1 on the search heuristic (1: plain A*)")
      ->capture_default_str();
  bp->add_flag("--exact-search", a->exact_search,
               "voxroad: A* with one state per (edge, direction) instead of per region");
  bp->add_flag("--forward-only", a->forward_only,
               "voxroad: always search from the start (no choice of direction)");
  bp->add_flag("--in-regions", a->in_regions,
               "voxroad: keep every segment inside one region (no straightening)");
  bp->add_option("--json", a->json, "Write the results as JSON");
  bp->add_option("--ompl-log", a->ompl_log,
                 "Write OMPL's benchmark log (Planner Arena) for the first map's middle query");
  bp->add_option("--ompl-log-runs", a->ompl_log_runs, "Runs per planner in the OMPL log")
      ->capture_default_str()
      ->check(positive());
  bp->callback([a, &global]() {
    runThroughModule<PlanBenchEntry>(VOXROAD_MODULE_FILE_PLAN_BENCH, kPlanBenchEntry, *a, global);
  });
}
#endif

void registerPlanCommands(CLI::App& app, CLI::App& bench, const GlobalOptions& global) {
#ifdef VOXROAD_HAVE_OMPL
  registerPlanBench(bench, global);
#else
  (void)bench;
#endif
  auto args = std::make_shared<PlanArgs>();
  CLI::App* plan = app.add_subcommand("plan", "Shortest path through the roadmap's regions");
  plan->add_option("roadmap", args->path, "Roadmap file (.vrm)")->required();
  plan->add_option("--from", args->from, std::string("Start ") + kPointHelp)
      ->expected(2, 3)
      ->required();
  plan->add_option("--to", args->to, std::string("Goal ") + kPointHelp)->expected(2, 3)->required();
  plan->add_option("--json", args->json, "Write the result as JSON");
  plan->add_option("--csv", args->csv,
                   "Write the waypoints as a path CSV (x,y,z; what `export --path` reads)");
  plan->add_option("--time-limit", args->time_limit_s, "Time budget of the query (s)")
      ->capture_default_str();
  plan->add_option("--alternatives", args->alternatives,
                   "Re-searches with refined transition points")
      ->capture_default_str();
  plan->add_option("--heuristic-weight", args->heuristic_weight,
                   "Weight >= 1 on the search heuristic (1: plain A*)")
      ->capture_default_str();
  plan->add_flag("--in-regions", args->in_regions,
                 "Keep every segment inside one region (no straightening; for users of the "
                 "regions, e.g. GCS)");
  plan->callback([args]() {
    refuseOverwritingInput(args->path, args->csv, "--csv");
    const Roadmap rm = loadForQueries(args->path, {{"--from", args->from}, {"--to", args->to}});
    PlannerOptions options = commandPlannerOptions();
    options.time_limit_s = args->time_limit_s;
    options.alternatives = args->alternatives;
    options.heuristic_weight = args->heuristic_weight;
    options.straighten = !args->in_regions;
    options.validate();
    const Vec3 from = pointOf(rm, args->from, "--from");
    const Vec3 to = pointOf(rm, args->to, "--to");
    const PlanResult r = checkedPlan(rm, from, to, options);
    if (!args->json.empty()) {
      writeJsonFile(resultJson(rm, r), args->json);
    }
    requireSolved(r);
    if (!args->csv.empty()) writePathCsv(r.waypoints, args->csv);
    char line[200];
    std::snprintf(line, sizeof line,
                  "length: %.4f m (in the regions: %.4f m; through the witnesses: %.4f m), %zu "
                  "waypoints\n",
                  r.length_m, r.region_path_length_m, r.unrefined_length_m, r.waypoints.size());
    std::cout << line;
    std::snprintf(line, sizeof line,
                  "time: %.3f ms (locate %.3f, search %.3f, refine %.3f, check %.3f, straighten "
                  "%.3f; sequences tried: %d)\n",
                  r.total_ms, r.locate_ms, r.search_ms, r.refine_ms, r.validate_ms, r.straighten_ms,
                  r.sequences_tried);
    std::cout << line;
    const bool outside = std::find(r.regions.begin(), r.regions.end(), -1) != r.regions.end();
    std::cout << "exact check: passed, every segment is free of the occupied voxels"
              << (outside ? " (region -1: a joining or straightened segment, in no one region)"
                          : "")
              << "\n";
    for (std::size_t k = 0; k < r.waypoints.size(); ++k) {
      std::cout << "  " << coordinatesText(rm, r.waypoints[k]);
      if (k < r.regions.size()) std::cout << "  region " << r.regions[k];
      std::cout << '\n';
    }
  });
}

}  // namespace voxroad::cli
