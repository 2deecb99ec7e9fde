// `voxroad plan` (and `voxroad bench plan`, plan_bench.cpp).
#include "plan_commands.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "exit_codes.hpp"
#include "json_output.hpp"
#include "map_input.hpp"
#include "number_checks.hpp"
#include "plan_bench.hpp"
#include "roadmap_points.hpp"
#include "stats_table.hpp"
#include "tool_modules.hpp"
#include "voxroad/error.hpp"
#include "voxroad/io/path_csv.hpp"
#include "voxroad/io/query_csv.hpp"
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
  std::string queries;
  double time_limit_s = commandPlannerOptions().time_limit_s;
  int alternatives = commandPlannerOptions().alternatives;
  double heuristic_weight = commandPlannerOptions().heuristic_weight;
  bool in_regions = false;
  std::vector<double> height_band;
};

// The query engine's options of the command line.
QueryEngineOptions engineOptions(const PlanArgs& args) {
  QueryEngineOptions o;
  if (!args.height_band.empty()) o.height_band_m = {args.height_band[0], args.height_band[1]};
  return o;
}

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

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// One line of a batch: "query 3 (line 5): solved, 12.3456 m, 4 waypoints, 0.412 ms".
std::string batchLine(std::size_t k, std::size_t line, const PlanResult& r,
                      const std::string& bad_end) {
  const std::string out = format("query %zu (line %zu): ", k, line);
  if (r.status == PlanStatus::kSolved) {
    return out + format("solved, %.4f m, %zu waypoints, %.3f ms", r.length_m, r.waypoints.size(),
                        r.total_ms);
  }
  return out + "no path: " + toString(r.status) + " (" + (bad_end.empty() ? r.message : bad_end) +
         ")";
}

// Nearest-rank quantile of sorted, non-empty values.
double rankQuantile(const std::vector<double>& sorted, double q) {
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::max<std::size_t>(rank, 1) - 1];
}

// `voxroad plan ROADMAP --queries FILE`: every query of the file on one engine, a line each,
// a summary, and (--json) every result with the summary. Exit 3 when a query has no path.
void runBatch(const PlanArgs& args, const PlannerOptions& options) {
  const QueryCsv file = readQueryCsv(args.queries);
  const Roadmap rm = loadForQueries(args.path, {});
  if (file.dimensions == 2 && !rm.isPlanar()) {
    throwInputError("query CSV '", args.queries, "' has X Y points, but the roadmap is 3D (",
                    rm.frame().dims().z(), " layers): give start_x,start_y,start_z,goal_x,...");
  }
  const auto onMap = [&](const Vec3& p) {
    return file.dimensions == 2 ? rm.frame().pointOnPlane(p.x(), p.y()) : p;
  };
  const auto t0 = std::chrono::steady_clock::now();
  const RoadmapQuery query(rm, engineOptions(args));
  json results = json::array();
  std::vector<double> ms;
  int solved = 0;
  std::map<std::string, int> statuses;
  for (std::size_t k = 0; k < file.starts.size(); ++k) {
    const Vec3 from = onMap(file.starts[k]);
    const Vec3 to = onMap(file.goals[k]);
    const PlanResult r = query.plan(from, to, options);
    const std::string bad_end = endFailureMessage(rm, r, from, to);
    std::cout << batchLine(k, file.lines[k], r, bad_end) << "\n";
    ms.push_back(r.total_ms);
    solved += r.status == PlanStatus::kSolved ? 1 : 0;
    ++statuses[toString(r.status)];
    if (!args.json.empty()) {
      json j = resultJson(rm, r);
      j["line"] = file.lines[k];
      if (!bad_end.empty()) j["message"] = bad_end;
      results.push_back(std::move(j));
    }
  }
  const double wall_s = msSince(t0) / 1000.0;
  std::vector<double> sorted = ms;
  std::sort(sorted.begin(), sorted.end());
  std::cout << format(
      "queries: %zu, solved %d; query ms: median %.3f, p99 %.3f, max %.3f; wall %.3f s "
      "(with the engine's set-up)\n",
      ms.size(), solved, rankQuantile(sorted, 0.5), rankQuantile(sorted, 0.99), sorted.back(),
      wall_s);
  for (const auto& [status, count] : statuses) {
    if (status != toString(PlanStatus::kSolved))
      std::cout << "  " << status << ": " << count << "\n";
  }
  if (!args.json.empty()) {
    const json summary = {{"queries", ms.size()},
                          {"solved", solved},
                          {"statuses", statuses},
                          {"query_ms_median", rankQuantile(sorted, 0.5)},
                          {"query_ms_p99", rankQuantile(sorted, 0.99)},
                          {"query_ms_max", sorted.back()},
                          {"wall_s", wall_s}};
    writeJsonFile({{"summary", summary}, {"results", results}}, args.json);
  }
  if (solved < static_cast<int>(ms.size())) throw CLI::RuntimeError(kExitNoPath);
}

}  // namespace

PlannerOptions commandPlannerOptions() {
  return PlannerOptions{};
}

PlanResult checkedPlan(const Roadmap& rm, const Vec3& from, const Vec3& to,
                       const PlannerOptions& options, const QueryEngineOptions& engine) {
  const RoadmapQuery query(rm, engine);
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
  bp->add_option("--short-search-expansions", a->short_search_expansions,
                 "voxroad: with --alternatives 0, also search in the other direction when the "
                 "first search expanded at most this many regions (0: never)")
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
  bp->add_option("--prm-construction-s", a->prm_construction_s,
                 "PRM*: seconds its roadmap grows on each map before the queries")
      ->capture_default_str()
      ->check(positive());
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
  CLI::Option* from =
      plan->add_option("--from", args->from, std::string("Start ") + kPointHelp)->expected(2, 3);
  CLI::Option* to =
      plan->add_option("--to", args->to, std::string("Goal ") + kPointHelp)->expected(2, 3);
  CLI::Option* batch =
      plan->add_option("--queries", args->queries,
                       "Answer every query of a CSV (header start_x,start_y,start_z,goal_x,"
                       "goal_y,goal_z; X Y points on a 2D roadmap), a line each and a summary")
          ->excludes(from)
          ->excludes(to);
  plan->add_option("--json", args->json, "Write the result as JSON");
  plan->add_option("--csv", args->csv,
                   "Write the waypoints as a path CSV (x,y,z; what `export --path` reads)")
      ->excludes(batch);
  plan->add_option("--time-limit", args->time_limit_s, "Time budget of the query (s)")
      ->capture_default_str();
  plan->add_option("--alternatives", args->alternatives,
                   "Re-searches with refined transition points")
      ->capture_default_str();
  plan->add_option("--heuristic-weight", args->heuristic_weight,
                   "Weight >= 1 on the search heuristic (1: plain A*)")
      ->capture_default_str();
  plan->add_option("--height-band", args->height_band,
                   "Keep the path at heights Z0 <= z <= Z1 (m; 3D roadmaps), e.g. a ground "
                   "robot's on an extruded floor plan")
      ->expected(2);
  plan->add_flag("--in-regions", args->in_regions,
                 "Keep every segment inside one region (no straightening; for users of the "
                 "regions, e.g. GCS)");
  plan->callback([args]() {
    PlannerOptions options = commandPlannerOptions();
    options.time_limit_s = args->time_limit_s;
    options.alternatives = args->alternatives;
    options.heuristic_weight = args->heuristic_weight;
    options.straighten = !args->in_regions;
    options.validate();
    if (!args->queries.empty()) {
      refuseOverwritingInput(args->path, args->json, "--json");
      refuseOverwritingInput(args->queries, args->json, "--json");
      runBatch(*args, options);
      return;
    }
    if (args->from.empty() || args->to.empty())
      throwInputError("plan: give --from and --to, or --queries FILE");
    refuseOverwritingInput(args->path, args->csv, "--csv");
    const Roadmap rm = loadForQueries(args->path, {{"--from", args->from}, {"--to", args->to}});
    const Vec3 from = pointOf(rm, args->from, "--from");
    const Vec3 to = pointOf(rm, args->to, "--to");
    const PlanResult r = checkedPlan(rm, from, to, options, engineOptions(*args));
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
