// `voxroad bench plan`: roadmap queries against OMPL's sampling planners and voxel A* on the
// same queries, validity checker and motion validator (docs/benchmarks.md §3). Built as a module
// that the tool loads for this command only (plan_bench.hpp): nothing else needs OMPL.
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/config.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "commands.hpp"
#include "internal/atomic_file.hpp"
#include "json_output.hpp"
#include "map_input.hpp"
#include "plan_bench.hpp"
#include "progress.hpp"
#include "stats_table.hpp"
#include "tool_modules.hpp"
#include "voxroad/error.hpp"
#include "voxroad/grid/voxel_astar.hpp"
#include "voxroad/io/movingai.hpp"
#include "voxroad/plan/ompl_planner.hpp"
#include "voxroad/plan/roadmap_query.hpp"
#include "voxroad/plan/segment_check.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"

namespace voxroad::cli {

namespace {

namespace fs = std::filesystem;
namespace ob = ompl::base;
namespace og = ompl::geometric;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr double kLengthSlackM = 1e-6;  // "length <= optimal" and "at least as short"
constexpr std::uint64_t kPairSeed = 20240611;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// Linear-interpolation quantile (q in [0, 1]); 0 for no values.
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

struct Query {
  Vec3 start = Vec3::Zero();
  Vec3 goal = Vec3::Zero();
  double optimal_m = -1.0;  ///< reference length; < 0 when start and goal are not connected
};

/// One method's outcome on one query.
struct Outcome {
  bool solved = false;
  bool unreachable = false;  ///< reported as proven unreachable
  double length_m = 0.0;
  double ms = 0.0;             ///< time to the returned path (or to giving up)
  bool recheck_ok = true;      ///< every segment free by SegmentChecker
  double threshold_ms = -1.0;  ///< RRT* / BIT* / PRM*: time to a path <= voxroad's; < 0 not
                               ///< reached
  bool has_threshold = false;  ///< a threshold was set (voxroad solved the query)
  /// OMPL planners: (ms, length) of each shorter path found, in time order (the returned one
  /// last): the time-to-length curve.
  std::vector<std::pair<double, double>> trace;
  /// voxroad: the query's stages (ms), in the order of kStageNames.
  std::array<double, 5> stage_ms{};
  double expansions = 0.0;  ///< voxroad: regions expanded by the searches
};

/// The stages of a voxroad query (PlanResult's timings).
const std::array<const char*, 5> kStageNames = {"locate", "search", "refine", "check",
                                                "straighten"};

/// Per-method results of one map.
struct MethodRun {
  std::string key;   ///< JSON name
  std::string name;  ///< table name
  bool uses_threshold = false;
  double budget_s = 0.0;  ///< 0: not a budgeted planner
  std::vector<Outcome> outcomes;
};

bool pathIsFree(const SegmentChecker& checker, const std::vector<Vec3>& pts) {
  if (pts.empty()) return false;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    if (!checker.segmentIsFree(pts[i], pts[i + 1])) return false;
  }
  return checker.pointIsFree(pts.front());
}

double polylineLength(const std::vector<Vec3>& pts) {
  double len = 0.0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i)
    len += (pts[i + 1] - pts[i]).norm();
  return len;
}

std::string budgetText(double s) {
  return format("%gs", s);
}

/// The OMPL planners of the comparison.
enum class OmplKind { kRrtConnect, kRrtStar, kPrmStar, kBitStar };

ob::PlannerPtr makePlanner(OmplKind kind, const ob::SpaceInformationPtr& si) {
  switch (kind) {
    case OmplKind::kRrtConnect:
      return std::make_shared<og::RRTConnect>(si);
    case OmplKind::kRrtStar:
      return std::make_shared<og::RRTstar>(si);
    case OmplKind::kPrmStar:
      return std::make_shared<og::PRMstar>(si);
    case OmplKind::kBitStar:
      return std::make_shared<og::BITstar>(si);
  }
  return nullptr;
}

std::vector<Vec3> pathPoints(const ob::StateSpace& space, const og::PathGeometric& path) {
  std::vector<Vec3> pts;
  pts.reserve(path.getStateCount());
  for (std::size_t i = 0; i < path.getStateCount(); ++i)
    pts.push_back(statePosition(space, path.getState(i)));
  return pts;
}

/// Time (ms) at which `trace` first reaches a length <= limit_m, or -1.
double timeToLength(const std::vector<std::pair<double, double>>& trace, double limit_m) {
  for (const auto& [ms, length] : trace) {
    if (length <= limit_m + kLengthSlackM) return ms;
  }
  return -1.0;
}

/// The OMPL side of one map: the space information with voxroad's checkers, and PRM*'s
/// roadmap, grown once before the queries (a multi-query planner, as PRM* is meant to be used).
struct OmplSetup {
  ob::SpaceInformationPtr si;
  std::shared_ptr<og::PRMstar> prm;
  double prm_construction_ms = 0.0;
  unsigned prm_milestones = 0;
};

/// One OMPL query, each planner as its authors intend: RRTConnect stops at its first path, which
/// PathSimplifier::simplifyMax then shortens; RRT* and BIT* refine their path to the end of the
/// budget (every improvement is recorded); PRM* answers from its prebuilt roadmap, growing it
/// while it searches, and stops at a path no longer than voxroad's (threshold_m >= 0) or at the
/// budget.
Outcome runOmpl(OmplKind kind, const OmplSetup& setup, const SegmentChecker& checker,
                const Query& q, double budget_s, double threshold_m) {
  Outcome o;
  const ob::SpaceInformationPtr& si = setup.si;
  const ob::StateSpace& space = *si->getStateSpace();
  ob::ScopedState<> start(si->getStateSpace()), goal(si->getStateSpace());
  setStatePosition(space, q.start, start.get());
  setStatePosition(space, q.goal, goal.get());
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(start, goal);
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  o.has_threshold = threshold_m >= 0.0;
  // Only PRM* stops at voxroad's length; RRT* and BIT* never meet the default threshold, so
  // they run to the budget.
  if (kind == OmplKind::kPrmStar && o.has_threshold)
    objective->setCostThreshold(ob::Cost(threshold_m + kLengthSlackM));
  pdef->setOptimizationObjective(objective);
  Clock::time_point t0 = Clock::now();
  pdef->setIntermediateSolutionCallback(
      [&](const ob::Planner*, const std::vector<const ob::State*>&, const ob::Cost cost) {
        if (o.trace.empty() || cost.value() < o.trace.back().second)
          o.trace.emplace_back(msSince(t0), cost.value());
      });
  ob::PlannerPtr planner;
  if (kind == OmplKind::kPrmStar) {
    setup.prm->clearQuery();  // keeps the roadmap
    planner = setup.prm;
  } else {
    planner = makePlanner(kind, si);
  }
  planner->setProblemDefinition(pdef);
  t0 = Clock::now();
  planner->setup();
  const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(budget_s));
  // PRM* keeps the problem definition after this query: its callback must not outlive `o`.
  pdef->setIntermediateSolutionCallback(nullptr);
  if (status != ob::PlannerStatus::EXACT_SOLUTION || !pdef->hasExactSolution()) {
    o.ms = msSince(t0);
    return o;
  }
  auto path = std::static_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
  og::PathGeometric result(*path);
  if (kind == OmplKind::kRrtConnect) {
    o.trace.emplace_back(msSince(t0), result.length());
    og::PathSimplifier simplifier(si, pdef->getGoal(), objective);
    simplifier.simplifyMax(result);
  }
  o.ms = msSince(t0);
  o.solved = true;
  o.length_m = result.length();
  if (o.trace.empty() || o.length_m < o.trace.back().second) o.trace.emplace_back(o.ms, o.length_m);
  if (o.has_threshold) o.threshold_ms = timeToLength(o.trace, threshold_m);
  o.recheck_ok = pathIsFree(checker, pathPoints(space, result));
  return o;
}

/// PRM*'s roadmap for a map, grown for construction_s before any query.
void growPrm(OmplSetup& setup, const Query& first, double construction_s) {
  setup.prm = std::make_shared<og::PRMstar>(setup.si);
  auto pdef = std::make_shared<ob::ProblemDefinition>(setup.si);
  ob::ScopedState<> start(setup.si->getStateSpace()), goal(setup.si->getStateSpace());
  setStatePosition(*setup.si->getStateSpace(), first.start, start.get());
  setStatePosition(*setup.si->getStateSpace(), first.goal, goal.get());
  pdef->setStartAndGoalStates(start, goal);
  setup.prm->setProblemDefinition(pdef);
  setup.prm->setup();
  const Clock::time_point t0 = Clock::now();
  setup.prm->growRoadmap(construction_s);
  setup.prm_construction_ms = msSince(t0);
  setup.prm_milestones = setup.prm->milestoneCount();
}

/// MovingAI scenarios (start / goal voxel centres), or random free voxel-centre pairs with the
/// voxel A* length as the reference.
std::vector<Query> makeQueries(const std::string& path, const Roadmap& rm,
                               const OccupancyGrid& grid, int count, bool* movingai) {
  std::vector<Query> queries;
  const double res = rm.frame().resolutionM();
  const std::string scen = path + ".3dscen";
  *movingai = fs::path(path).extension() == ".3dmap";
  if (*movingai) {
    if (!fs::is_regular_file(scen)) throwInputError("--maps: no scenario file '", scen, "'");
    const std::vector<MovingAiProblem> problems = readMovingAiScenarios(scen);
    // Evenly spaced over the file, which lists the scenarios by increasing difficulty.
    const std::size_t n = std::min(problems.size(), static_cast<std::size_t>(count));
    for (std::size_t i = 0; i < n; ++i) {
      const MovingAiProblem& p = problems[i * problems.size() / n];
      Query q;
      q.start = (p.start.cast<double>().array() + 0.5).matrix() * res;
      q.goal = (p.goal.cast<double>().array() + 0.5).matrix() * res;
      q.optimal_m = p.optimal_length * res;
      queries.push_back(q);
    }
    return queries;
  }
  std::vector<std::size_t> free;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (grid.at(i) == kFree) free.push_back(i);
  }
  if (free.empty()) throwInputError("--maps: '", path, "' has no free voxel");
  std::mt19937_64 rng(kPairSeed);
  std::uniform_int_distribution<std::size_t> pick(0, free.size() - 1);
  auto centre = [&](std::size_t lin) {
    const Voxel v = grid.voxelOfIndex(lin);
    return Vec3(grid.cornerM() + res * Vec3(v.x + 0.5, v.y + 0.5, v.z + 0.5));
  };
  for (int i = 0; i < count; ++i) {
    Query q;
    q.start = centre(free[pick(rng)]);
    q.goal = centre(free[pick(rng)]);
    queries.push_back(q);
  }
  return queries;
}

/// The time-to-length curves: multiples of voxroad's length.
constexpr std::array<double, 6> kCurveRatios = {2.0, 1.5, 1.2, 1.1, 1.05, 1.0};

struct Summary {
  int queries = 0;
  int feasible = 0;
  int solved = 0;
  int unreachable_true = 0;
  int unreachable_reported = 0;
  int recheck_failures = 0;
  std::vector<double> ratios;
  int le_optimal = 0;
  std::vector<double> ms;
  int threshold_set = 0;
  int threshold_reached = 0;
  std::vector<double> threshold_ms;
  std::vector<double> speedup_lower;  ///< (time to voxroad's length, or budget) / voxroad time
  std::array<std::vector<double>, 5> stage_ms;  ///< voxroad: per stage, per query
  std::vector<double> expansions;               ///< voxroad: per query
  /// OMPL planners, on the queries voxroad solved: time to a path within kCurveRatios[k] of
  /// voxroad's length (ms, the queries that reached it) and how many queries there were.
  std::array<std::vector<double>, kCurveRatios.size()> ratio_ms;
  int ratio_queries = 0;
};

void accumulate(Summary& s, const std::vector<Query>& queries, const MethodRun& m,
                const MethodRun* voxroad) {
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const Query& q = queries[i];
    const Outcome& o = m.outcomes[i];
    ++s.queries;
    const bool feasible = q.optimal_m >= 0.0;
    if (feasible) ++s.feasible;
    if (!feasible) ++s.unreachable_true;
    if (o.unreachable) ++s.unreachable_reported;
    s.ms.push_back(o.ms);
    for (std::size_t k = 0; k < kStageNames.size(); ++k)
      s.stage_ms[k].push_back(o.stage_ms[k]);
    s.expansions.push_back(o.expansions);
    if (o.solved) {
      ++s.solved;
      if (!o.recheck_ok) ++s.recheck_failures;
      if (feasible && q.optimal_m > 0.0) {
        s.ratios.push_back(o.length_m / q.optimal_m);
        if (o.length_m <= q.optimal_m + kLengthSlackM) ++s.le_optimal;
      }
    }
    if (!o.trace.empty() || (m.budget_s > 0.0 && voxroad->outcomes[i].solved)) {
      if (voxroad->outcomes[i].solved) {
        ++s.ratio_queries;
        for (std::size_t k = 0; k < kCurveRatios.size(); ++k) {
          const double t = timeToLength(o.trace, kCurveRatios[k] * voxroad->outcomes[i].length_m);
          if (t >= 0.0) s.ratio_ms[k].push_back(t);
        }
      }
    }
    if (m.uses_threshold && o.has_threshold) {
      ++s.threshold_set;
      const double vox_ms = std::max(voxroad->outcomes[i].ms, 1e-6);
      if (o.threshold_ms >= 0.0) {
        ++s.threshold_reached;
        s.threshold_ms.push_back(o.threshold_ms);
        s.speedup_lower.push_back(o.threshold_ms / vox_ms);
      } else {
        s.speedup_lower.push_back(1000.0 * m.budget_s / vox_ms);
      }
    }
  }
}

json summaryJson(const Summary& s, const MethodRun& m) {
  const Aggregate r = aggregate(s.ratios);
  json j = {{"queries", s.queries},
            {"feasible", s.feasible},
            {"solved", s.solved},
            {"solved_fraction", s.feasible > 0 ? static_cast<double>(s.solved) / s.feasible : 1.0},
            {"unreachable", s.unreachable_true},
            {"unreachable_reported", s.unreachable_reported},
            {"recheck_failures", s.recheck_failures},
            {"length_ratio", {{"mean", r.mean}, {"median", r.median}, {"max", r.max}}},
            {"length_le_optimal_fraction",
             s.ratios.empty() ? 0.0 : static_cast<double>(s.le_optimal) / s.ratios.size()},
            {"query_ms", {{"median", quantile(s.ms, 0.5)}, {"p99", quantile(s.ms, 0.99)}}}};
  if (m.key == "voxroad") {
    for (std::size_t k = 0; k < kStageNames.size(); ++k) {
      const std::vector<double>& v = s.stage_ms[k];
      j["stage_ms"][kStageNames[k]] = {
          {"median", quantile(v, 0.5)},
          {"mean", v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / v.size()},
          {"p99", quantile(v, 0.99)}};
    }
    j["search_expansions"] = {
        {"median", quantile(s.expansions, 0.5)},
        {"mean", std::accumulate(s.expansions.begin(), s.expansions.end(), 0.0) /
                     std::max<std::size_t>(s.expansions.size(), 1)}};
  }
  if (m.budget_s > 0.0) {
    j["budget_s"] = m.budget_s;
    for (std::size_t k = 0; k < kCurveRatios.size(); ++k) {
      j["time_to_ratio_ms"][format("%g", kCurveRatios[k])] = {
          {"queries", s.ratio_queries},
          {"reached", s.ratio_ms[k].size()},
          {"median", quantile(s.ratio_ms[k], 0.5)}};
    }
  }
  if (m.uses_threshold) {
    j["cost_threshold_set"] = s.threshold_set;
    j["cost_threshold_reached"] = s.threshold_reached;
    j["time_to_threshold_ms"] = {{"median", quantile(s.threshold_ms, 0.5)},
                                 {"p99", quantile(s.threshold_ms, 0.99)}};
    j["speedup_vs_voxroad_lower_bound"] = {
        {"min", s.speedup_lower.empty()
                    ? 0.0
                    : *std::min_element(s.speedup_lower.begin(), s.speedup_lower.end())},
        {"median", quantile(s.speedup_lower, 0.5)}};
  }
  return j;
}

void addTableRow(TextTable& table, const Summary& s, const MethodRun& m) {
  const Aggregate r = aggregate(s.ratios);
  std::string threshold = "";
  if (m.uses_threshold) {
    threshold = format("%d/%d", s.threshold_reached, s.threshold_set);
    if (!s.threshold_ms.empty()) threshold += format(" (%.1f ms)", quantile(s.threshold_ms, 0.5));
  }
  std::string speedup = "";
  if (!s.speedup_lower.empty()) {
    const double lo = *std::min_element(s.speedup_lower.begin(), s.speedup_lower.end());
    speedup = format(lo < 10.0 ? "%.1fx" : "%.0fx", lo);
  }
  table.addRow({m.name, format("%d/%d", s.solved, s.feasible),
                format("%d/%d", s.unreachable_reported, s.unreachable_true),
                s.ratios.empty() ? "-" : format("%.4f", r.mean),
                s.ratios.empty() ? "-" : format("%.4f", r.median),
                s.ratios.empty() ? "-" : format("%.4f", r.max),
                s.ratios.empty() ? "-" : format("%.1f", 100.0 * s.le_optimal / s.ratios.size()),
                format("%.3f", quantile(s.ms, 0.5)), format("%.3f", quantile(s.ms, 0.99)),
                std::to_string(s.recheck_failures), threshold, speedup});
}

// "voxroad stages, median / mean ms: locate a / b, ..." (a line, empty without queries).
std::string stagesText(const Summary& s) {
  if (s.ms.empty()) return "";
  std::string out = "voxroad stages, median / mean ms:";
  for (std::size_t k = 0; k < kStageNames.size(); ++k) {
    const std::vector<double>& v = s.stage_ms[k];
    out += format("%s %s %.3f / %.3f", k == 0 ? "" : ",", kStageNames[k], quantile(v, 0.5),
                  std::accumulate(v.begin(), v.end(), 0.0) / v.size());
  }
  return out + format("; expansions median %.0f, mean %.1f\n", quantile(s.expansions, 0.5),
                      std::accumulate(s.expansions.begin(), s.expansions.end(), 0.0) /
                          static_cast<double>(s.expansions.size()));
}

// Per OMPL planner: reached/queries and the median time to a path within each ratio of
// voxroad's length.
void addCurveRow(TextTable& table, const Summary& s, const MethodRun& m) {
  std::vector<std::string> row = {m.name};
  for (std::size_t k = 0; k < kCurveRatios.size(); ++k) {
    const std::vector<double>& v = s.ratio_ms[k];
    row.push_back(v.empty()
                      ? format("0/%d", s.ratio_queries)
                      : format("%zu/%d (%.1f ms)", v.size(), s.ratio_queries, quantile(v, 0.5)));
  }
  table.addRow(row);
}

TextTable makeCurveTable() {
  std::vector<std::string> head = {"time to <= r x voxroad's length"};
  for (const double r : kCurveRatios)
    head.push_back(format("r = %g", r));
  return TextTable(head);
}

TextTable makeTable() {
  return TextTable({"method", "solved", "unreach rep/true", "ratio mean", "ratio med", "ratio max",
                    "<= opt %", "ms med", "ms p99", "recheck fail", "<= voxroad (t med)",
                    "min speedup"});
}

/// "1.5.2" (Debian's OMPL_VERSION is empty; the numbers are set).
std::string omplVersion() {
  return format("%d.%d.%d", OMPL_MAJOR_VERSION, OMPL_MINOR_VERSION, OMPL_PATCH_VERSION);
}

void writeOmplLog(const std::string& out, const std::shared_ptr<const Roadmap>& rm, const Query& q,
                  double budget_s, int runs, const std::string& map_name) {
  og::SimpleSetup ss(makePositionSpace(*rm));
  setVoxelCheckers(ss.getSpaceInformation(), rm);
  const ob::StateSpace& space = *ss.getStateSpace();
  ob::ScopedState<> start(ss.getStateSpace()), goal(ss.getStateSpace());
  setStatePosition(space, q.start, start.get());
  setStatePosition(space, q.goal, goal.get());
  ss.setStartAndGoalStates(start, goal);
  ss.setOptimizationObjective(
      std::make_shared<ob::PathLengthOptimizationObjective>(ss.getSpaceInformation()));
  ss.setup();
  ompl::tools::Benchmark b(ss, "voxroad_" + map_name);
  const ob::SpaceInformationPtr& si = ss.getSpaceInformation();
  b.addPlanner(std::make_shared<RoadmapPlanner>(si, rm));
  b.addPlanner(std::make_shared<og::RRTConnect>(si));
  b.addPlanner(std::make_shared<og::RRTstar>(si));
  b.addPlanner(std::make_shared<og::PRMstar>(si));
  b.addPlanner(std::make_shared<og::BITstar>(si));
  ompl::tools::Benchmark::Request req(budget_s, 4096.0, static_cast<unsigned>(runs), 0.05, false,
                                      false, true);
  b.benchmark(req);
  // Saved beside the output, then copied into it with the OMPL version filled in (the build's
  // OMPL_VERSION string is empty on Debian) and renamed over it.
  const std::string raw = out + ".ompl";
  if (!b.saveResultsToFile(raw.c_str())) throwInputError("--ompl-log: cannot write '", raw, "'");
  std::ifstream in(raw);
  const auto removeRaw = [&raw] {
    std::error_code ignored;
    fs::remove(raw, ignored);
  };
  detail::AtomicFile file(out, "--ompl-log", false);
  for (std::string line; in && std::getline(in, line);) {
    if (line.rfind("OMPL version", 0) == 0) line = "OMPL version " + omplVersion();
    file.stream() << line << '\n';
  }
  const bool read_ok = in.eof() && !in.bad();
  in.close();
  removeRaw();
  if (!read_ok) throwInputError("--ompl-log: cannot read back '", raw, "'");
  file.commit();
}

}  // namespace

void runPlanBench(const PlanBenchArgs& args, const GlobalOptions& global) {
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  const std::vector<std::pair<OmplKind, std::string>> kinds = {
      {OmplKind::kRrtConnect, "rrt_connect"},
      {OmplKind::kRrtStar, "rrt_star"},
      {OmplKind::kPrmStar, "prm_star"},
      {OmplKind::kBitStar, "bit_star"}};
  const std::vector<std::string> labels = {"RRTConnect+simplify", "RRT*", "PRM*", "BIT*"};
  const auto wanted = [&args](const std::string& key) {
    return args.planners.empty() ||
           std::find(args.planners.begin(), args.planners.end(), key) != args.planners.end();
  };
  json out = {{"benchmark", "plan"},
              {"threads", 1},
              {"ompl_version", omplVersion()},
              {"prm_construction_s", args.prm_construction_s},
              {"queries_per_map", args.queries},
              {"budgets_s", args.budgets_s},
              {"crop_margin_voxels", args.map.crop_margin_voxels},
              {"voxroad_options",
               {{"alternatives", args.alternatives},
                {"short_search_expansions", args.short_search_expansions},
                {"heuristic_weight", args.heuristic_weight},
                {"exact_transition_search", args.exact_search},
                {"choose_direction", !args.forward_only},
                {"straighten", !args.in_regions}}},
              {"maps", json::array()}};
  std::vector<std::string> keys;
  std::vector<Summary> pooled;
  std::vector<MethodRun> templates;
  for (const std::string& file : listMapFiles(args.maps, isMapFile, "map")) {
    MapArgs ma = args.map;
    ma.path = file;
    const std::string name = mapName(ma);
    const OccupancyGrid map = loadMap(ma);
    RoadmapOptions ro;
    ro.robot = RobotBody::sphere(args.robot_radius_m);
    ro.source = file;
    RoadmapStats stats;
    const Roadmap built = buildRoadmap(map, ro, &stats);
    // Not owning: `built` outlives everything of this map that holds the pointer, and moving
    // it into a shared Roadmap would copy its graph.
    const std::shared_ptr<const Roadmap> rm(std::shared_ptr<const Roadmap>(), &built);
    const OccupancyGrid grid = rm->occupancyGrid();
    const SegmentChecker checker(*rm);
    const RoadmapQuery query(*rm);
    bool movingai = false;
    std::vector<Query> queries = makeQueries(file, *rm, grid, args.queries, &movingai);

    // Voxel A* on the roadmap's occupancy (also the reference length of random pairs).
    MethodRun astar{"voxel_astar", "voxel A*", false, 0.0, {}};
    for (Query& q : queries) {
      if (!wanted("voxel_astar") && movingai) break;
      Outcome o;
      const Clock::time_point t0 = Clock::now();
      const std::optional<VoxelPath> p =
          voxelAStar(grid, grid.voxelOf(q.start), grid.voxelOf(q.goal));
      o.ms = msSince(t0);
      if (p) {
        o.solved = true;
        o.length_m = p->length_m;
        std::vector<Vec3> pts;
        for (const Voxel& v : p->voxels)
          pts.push_back(grid.cornerM() +
                        grid.resolutionM() * Vec3(v.x + 0.5, v.y + 0.5, v.z + 0.5));
        pts.front() = q.start;
        pts.back() = q.goal;
        o.recheck_ok = pathIsFree(checker, pts);
        if (!movingai) q.optimal_m = p->length_m;
      } else if (!movingai) {
        q.optimal_m = -1.0;
      }
      astar.outcomes.push_back(o);
    }

    MethodRun vox{"voxroad", "voxroad", false, 0.0, {}};
    PlannerOptions po;
    po.alternatives = args.alternatives;
    po.short_search_expansions = args.short_search_expansions;
    po.heuristic_weight = args.heuristic_weight;
    po.exact_transition_search = args.exact_search;
    po.choose_direction = !args.forward_only;
    po.straighten = !args.in_regions;
    po.validate();
    for (const Query& q : queries) {
      Outcome o;
      const Clock::time_point t0 = Clock::now();
      const PlanResult r = query.plan(q.start, q.goal, po);
      o.ms = msSince(t0);
      o.stage_ms = {r.locate_ms, r.search_ms, r.refine_ms, r.validate_ms, r.straighten_ms};
      o.expansions = static_cast<double>(r.search_expansions);
      o.unreachable = r.status == PlanStatus::kUnreachable;
      if (r.status == PlanStatus::kSolved) {
        o.solved = true;
        o.length_m = polylineLength(r.waypoints);
        o.recheck_ok = pathIsFree(checker, r.waypoints);
      }
      vox.outcomes.push_back(o);
    }

    std::vector<MethodRun> runs;
    if (wanted("voxroad")) runs.push_back(vox);
    OmplSetup setup;
    setup.si = std::make_shared<ob::SpaceInformation>(makePositionSpace(*rm));
    setVoxelCheckers(setup.si, rm);
    setup.si->setup();
    if (wanted("prm_star") && !queries.empty())
      growPrm(setup, queries.front(), args.prm_construction_s);
    std::size_t ompl_kinds = 0;
    for (const auto& kind : kinds)
      ompl_kinds += wanted(kind.second) ? 1 : 0;
    ProgressBar bar("plan " + name, args.budgets_s.size() * ompl_kinds * queries.size(),
                    !global.quiet);
    std::size_t done = 0;
    for (double budget : args.budgets_s) {
      for (std::size_t k = 0; k < kinds.size(); ++k) {
        if (!wanted(kinds[k].second)) continue;
        const bool thr = kinds[k].first != OmplKind::kRrtConnect;
        const std::string suffix = args.budgets_s.size() > 1 ? "_" + budgetText(budget) : "";
        MethodRun m{
            kinds[k].second + suffix, labels[k] + " " + budgetText(budget), thr, budget, {}};
        for (std::size_t i = 0; i < queries.size(); ++i) {
          const double threshold = thr && vox.outcomes[i].solved ? vox.outcomes[i].length_m : -1.0;
          m.outcomes.push_back(
              runOmpl(kinds[k].first, setup, checker, queries[i], budget, threshold));
          bar.update(++done);
        }
        runs.push_back(std::move(m));
      }
    }
    bar.finish();
    if (wanted("voxel_astar")) runs.push_back(astar);

    if (!args.ompl_log.empty() && out["maps"].empty() && !queries.empty()) {
      writeOmplLog(args.ompl_log, rm, queries[queries.size() / 2], args.budgets_s.front(),
                   args.ompl_log_runs, name);
    }

    out["maps"].push_back(name);
    TextTable table = makeTable();
    TextTable curves = makeCurveTable();
    bool any_curve = false;
    std::string stages;
    for (std::size_t m = 0; m < runs.size(); ++m) {
      Summary s;
      accumulate(s, queries, runs[m], &vox);
      addTableRow(table, s, runs[m]);
      if (runs[m].budget_s > 0.0) {
        addCurveRow(curves, s, runs[m]);
        any_curve = true;
      }
      if (runs[m].key == "voxroad") stages = stagesText(s);
      json j = summaryJson(s, runs[m]);
      if (runs[m].key == "voxroad") {
        j["build_ms"] = stats.total_ms;
        j["regions"] = stats.regions;
        j["edges"] = stats.edges;
      }
      out["methods"][runs[m].key]["per_map"][name] = j;
      if (pooled.size() <= m) {
        pooled.emplace_back();
        templates.push_back(runs[m]);
      }
      accumulate(pooled[m], queries, runs[m], &vox);
    }
    std::cout << format(
        "map %s: %d x %d x %d voxels of %g m%s, %d regions, %lld edges, build "
        "%.1f ms; %zu %s\n\n",
        name.c_str(), map.nx(), map.ny(), map.nz(), map.resolutionM(),
        !movingai ? ""
        : ma.crop_margin_voxels >= 0
            ? format(" (cropped, margin %d)", ma.crop_margin_voxels).c_str()
            : " (uncropped)",
        stats.regions, static_cast<long long>(stats.edges), stats.total_ms, queries.size(),
        movingai ? "MovingAI scenarios (reference: optimal_length)"
                 : "random free voxel-centre pairs (reference: voxel A*)");
    table.print(std::cout);
    std::cout << stages << "\n";
    if (any_curve) {
      curves.print(std::cout);
      if (setup.prm) {
        std::cout << format("PRM* roadmap grown for %.0f ms before the queries: %u milestones\n",
                            setup.prm_construction_ms, setup.prm_milestones);
      }
      std::cout << "\n";
    }
    if (setup.prm) {
      out["methods"]["prm_star"]["construction"][name] = {{"ms", setup.prm_construction_ms},
                                                          {"milestones", setup.prm_milestones}};
    }
  }
  for (std::size_t m = 0; m < pooled.size(); ++m)
    out["methods"][templates[m].key]["summary"] = summaryJson(pooled[m], templates[m]);
  if (!args.json.empty()) {
    writeJsonFile(out, args.json);
  }
}

}  // namespace voxroad::cli

// The module's entry point (tool_modules.hpp).
extern "C" __attribute__((visibility("default"))) bool voxroad_run_plan_bench_v1(
    const voxroad::cli::PlanBenchArgs& args, const voxroad::cli::GlobalOptions& global,
    voxroad::cli::ModuleError& error) {
  return voxroad::cli::runInModule(error, [&] { voxroad::cli::runPlanBench(args, global); });
}
static_assert(std::is_same_v<decltype(&voxroad_run_plan_bench_v1), voxroad::cli::PlanBenchEntry>,
              "the entry point must match the tool's PlanBenchEntry");
