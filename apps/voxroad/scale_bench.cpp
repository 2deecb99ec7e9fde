// `voxroad bench scale`: the building-scale figures of one map (docs/benchmarks.md §6), each
// taken on a child process of this tool and, with --baseline, of another one, alternately:
// builds on 1 and 2 threads (the same bytes?), the untiled build's regions, the file's bytes
// per region, an update to an edited map against a full build of it (the same bytes?), and a
// cold plan and locate on the saved roadmap.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "json_output.hpp"
#include "map_input.hpp"
#include "stats_table.hpp"
#include "voxroad/error.hpp"
#include "voxroad/roadmap/roadmap.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"

namespace voxroad::cli {
namespace {

using nlohmann::json;

struct ScaleArgs {
  std::string map;
  std::string edited;
  std::string baseline;
  std::string json;
  std::string work = "scale-bench";
  bool untiled = false;
  bool single_thread = true;
  std::string build_options_text;
  std::vector<std::string> build_options;  // its words
};

// One child run: its wall time, its peak resident memory (wait4) and whether it exited 0.
struct ChildRun {
  bool ok = false;
  double wall_s = 0.0;
  double peak_rss_mb = 0.0;
};

extern "C" char** environ;

// Runs `exe args...` with its output to `log`.
ChildRun runChild(const std::string& exe, const std::vector<std::string>& args,
                  const std::string& log) {
  std::vector<std::string> argv_text{exe};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text)
    argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t files;
  if (posix_spawn_file_actions_init(&files) != 0) {
    throwInputError("bench scale: posix_spawn_file_actions_init failed");
  }
  const int opened = posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, log.c_str(),
                                                      O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int joined =
      opened == 0 ? posix_spawn_file_actions_adddup2(&files, STDOUT_FILENO, STDERR_FILENO) : opened;
  const auto t0 = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int started =
      joined == 0 ? posix_spawn(&pid, exe.c_str(), &files, nullptr, argv.data(), environ) : joined;
  posix_spawn_file_actions_destroy(&files);
  if (started != 0) {
    throwInputError("bench scale: cannot run '", exe, "' (log '", log,
                    "'): ", std::strerror(started));
  }
  int status = 0;
  rusage usage{};
  while (wait4(pid, &status, 0, &usage) < 0) {
    if (errno != EINTR) {
      const int error = errno;
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
      throwInputError("bench scale: wait4: ", std::strerror(error));
    }
  }
  ChildRun run;
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  run.peak_rss_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;  // KiB on Linux
  return run;
}

std::string selfExe() {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throwInputError("bench scale: cannot find this program (/proc/self/exe)");
  return p.string();
}

bool sameBytes(const std::string& a, const std::string& b) {
  std::ifstream x(a, std::ios::binary), y(b, std::ios::binary);
  if (!x || !y) return false;
  return std::equal(std::istreambuf_iterator<char>(x), std::istreambuf_iterator<char>(),
                    std::istreambuf_iterator<char>(y), std::istreambuf_iterator<char>());
}

json readJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) return json::object();
  try {
    return json::parse(in);
  } catch (const json::exception&) {
    return json::object();
  }
}

// Two far-apart points of the largest graph component of a roadmap (the interior points of
// its regions with the least and the most x + y + z) and whether its map is 2D.
struct FarPoints {
  Vec3 a, b;
  bool planar = false;
};
FarPoints farPointsOf(const std::string& path) {
  RoadmapLoadOptions lean;
  lean.keep_voxels = false;
  const Roadmap rm = loadRoadmap(path, nullptr, lean);
  if (rm.regionCount() == 0) throwInputError("roadmap '", path, "' has no region");
  std::vector<std::size_t> size(static_cast<std::size_t>(rm.componentCount()), 0);
  for (std::size_t r = 0; r < rm.regionCount(); ++r)
    ++size[static_cast<std::size_t>(rm.componentOf(static_cast<int>(r)))];
  const int largest = static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
  std::optional<Vec3> lo, hi;
  for (std::size_t r = 0; r < rm.regionCount(); ++r) {
    if (rm.componentOf(static_cast<int>(r)) != largest) continue;
    const Vec3 p = rm.regions()[r].interior_point_m;
    if (!lo || p.sum() < lo->sum()) lo = p;
    if (!hi || p.sum() > hi->sum()) hi = p;
  }
  return FarPoints{*lo, *hi, rm.isPlanar()};
}

// farPointsOf in a child process, so that this process stays small: a child's peak RSS
// (wait4) is at least that of the process it was spawned from. Empty if the child failed.
std::optional<FarPoints> farPoints(const std::string& path) {
  int fds[2];
  if (pipe(fds) != 0) return std::nullopt;
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return std::nullopt;
  }
  if (pid == 0) {
    close(fds[0]);
    int code = 1;
    try {
      const FarPoints f = farPointsOf(path);
      const double out[7] = {
          f.a.x(), f.a.y(), f.a.z(), f.b.x(), f.b.y(), f.b.z(), f.planar ? 1.0 : 0.0};
      code = write(fds[1], out, sizeof out) == static_cast<ssize_t>(sizeof out) ? 0 : 1;
    } catch (...) {
    }
    _exit(code);
  }
  close(fds[1]);
  double in[7];
  std::size_t got = 0;
  while (got < sizeof in) {
    const ssize_t n = read(fds[0], reinterpret_cast<char*>(in) + got, sizeof in - got);
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (got != sizeof in || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return std::nullopt;
  return FarPoints{Vec3(in[0], in[1], in[2]), Vec3(in[3], in[4], in[5]), in[6] != 0.0};
}

void appendPoint(std::vector<std::string>& out, const Vec3& p, bool planar) {
  for (int k = 0; k < (planar ? 2 : 3); ++k)
    out.push_back(format("%.9g", p[k]));
}

// The runs of one tool, step by step, into its figures.
class ToolRuns {
 public:
  ToolRuns(std::string exe, const std::string& tag, const ScaleArgs& args, bool quiet)
      : exe_(std::move(exe)),
        tag_(tag),
        args_(args),
        quiet_(quiet),
        dir_(std::filesystem::path(args.work) / tag) {
    std::filesystem::create_directories(dir_);
  }
  const json& figures() const { return j_; }

  void buildOneThread() {
    if (args_.single_thread) record("build_1_thread", build(args_.map, "t1", 1, {}), "t1");
  }
  void buildTwoThreads() {
    const ChildRun two = build(args_.map, "t2", 2, {});
    record("build_2_threads", two, "t2");
    built_ = two.ok;
    if (!built_) return;
    if (args_.single_thread && j_["build_1_thread"]["ok"].get<bool>()) {
      j_["identical_across_threads"] = sameBytes(file("t1.vrm"), file("t2.vrm"));
      j_["speedup_2_threads"] = j_["build_1_thread"]["wall_s"].get<double>() / two.wall_s;
    }
    const auto bytes = static_cast<double>(std::filesystem::file_size(file("t2.vrm")));
    const int regions = j_["build_2_threads"]["regions"].get<int>();
    j_["file_bytes"] = bytes;
    j_["bytes_per_region"] = regions > 0 ? bytes / regions : 0.0;
  }
  void buildUntiled() {
    if (!args_.untiled || !built_) return;
    record("build_untiled", build(args_.map, "untiled", 2, {"--tile-voxels", "1073741824"}, true),
           "untiled");
    const int untiled = j_["build_untiled"]["regions"].get<int>();
    if (j_["build_untiled"]["ok"].get<bool>() && untiled > 0) {
      j_["region_ratio_tiled_untiled"] = j_["build_2_threads"]["regions"].get<double>() / untiled;
    }
  }
  void buildEdited() {
    if (!args_.edited.empty() && built_)
      record("build_edited", build(args_.edited, "edited", 2, {}), "edited");
  }
  void update() {
    if (args_.edited.empty() || !built_) return;
    clean("update");
    std::vector<std::string> a{
        "update", file("t2.vrm"), args_.edited,        "-o", file("update.vrm"), "--threads",
        "2",      "--json",       file("update.json"), "-q"};
    a.insert(a.end(), args_.build_options.begin(), args_.build_options.end());
    step("update");
    const ChildRun run = runChild(exe_, a, file("update.log"));
    record("update", run, "update");
    const json u = readJson(file("update.json"));
    if (u.contains("update")) j_["update"]["rebuilt_tiles"] = u["update"]["rebuilt_tiles"].size();
    if (run.ok && j_["build_edited"]["ok"].get<bool>()) {
      j_["update"]["fraction_of_build"] = run.wall_s / j_["build_edited"]["wall_s"].get<double>();
      j_["update"]["identical_to_build"] = sameBytes(file("update.vrm"), file("edited.vrm"));
    }
  }
  void coldQueries() {
    if (!built_) return;
    const std::optional<FarPoints> ends = farPoints(file("t2.vrm"));
    if (!ends) {
      j_["cold_plan"] = {{"ok", false}};
      return;
    }
    std::vector<std::string> plan{"plan", file("t2.vrm"), "--from"};
    appendPoint(plan, ends->a, ends->planar);
    plan.emplace_back("--to");
    appendPoint(plan, ends->b, ends->planar);
    step("cold plan");
    const ChildRun p = runChild(exe_, plan, file("plan.log"));
    j_["cold_plan"] = {{"ok", p.ok}, {"wall_s", p.wall_s}, {"peak_rss_mb", p.peak_rss_mb}};
    std::vector<std::string> locate{"locate", file("t2.vrm")};
    appendPoint(locate, ends->a, ends->planar);
    step("cold locate");
    const ChildRun l = runChild(exe_, locate, file("locate.log"));
    j_["cold_locate"] = {{"ok", l.ok}, {"wall_s", l.wall_s}, {"peak_rss_mb", l.peak_rss_mb}};
  }

 private:
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  // Removes what an earlier run of a step left, so that a failed run shows no stale figure.
  void clean(const std::string& name) const {
    for (const char* ext : {".vrm", ".json", ".log"})
      std::filesystem::remove(file(name + ext));
  }
  void step(const std::string& what) const {
    if (!quiet_) std::cerr << "voxroad bench scale: " << tag_ << ": " << what << std::endl;
  }
  // `untiled`: the build options without their --tile-voxels (`more` sets it).
  ChildRun build(const std::string& map, const std::string& name, int threads,
                 const std::vector<std::string>& more, bool untiled = false) const {
    std::vector<std::string> a{"build",     map,
                               "-o",        file(name + ".vrm"),
                               "--threads", std::to_string(threads),
                               "--json",    file(name + ".json"),
                               "-q"};
    for (std::size_t i = 0; i < args_.build_options.size(); ++i) {
      const std::string& w = args_.build_options[i];
      if (untiled && w.rfind("--tile-voxels", 0) == 0) {
        i += w.find('=') == std::string::npos ? 1 : 0;  // and its value
        continue;
      }
      a.push_back(w);
    }
    a.insert(a.end(), more.begin(), more.end());
    step("build " + name);
    clean(name);
    return runChild(exe_, a, file(name + ".log"));
  }
  void record(const std::string& key, const ChildRun& run, const std::string& name) {
    const json stats = readJson(file(name + ".json"));
    j_[key] = {{"ok", run.ok},
               {"wall_s", run.wall_s},
               {"peak_rss_mb", run.peak_rss_mb},
               {"self_peak_rss_mb", stats.value("peak_rss_mb", 0.0)},
               {"regions", stats.value("regions", 0)},
               {"tiles", stats.value("tiles", 0)}};
  }

  std::string exe_;
  std::string tag_;
  const ScaleArgs& args_;
  bool quiet_;
  std::filesystem::path dir_;
  bool built_ = false;
  json j_;
};

// A figure of one tool for the table: `path` into its object, or "-".
std::string cell(const json& j, const std::vector<std::string>& path, const char* fmt) {
  const json* at = &j;
  // A step whose run failed shows no figure.
  if (j.contains(path.front()) && j[path.front()].is_object() &&
      !j[path.front()].value("ok", true)) {
    return "failed";
  }
  for (const std::string& k : path) {
    if (!at->is_object() || !at->contains(k)) return "-";
    at = &(*at)[k];
  }
  if (at->is_boolean()) return at->get<bool>() ? "yes" : "no";
  if (!at->is_number()) return "-";
  return format(fmt, at->get<double>());
}

void printTable(const std::vector<std::pair<std::string, json>>& tools) {
  struct Row {
    const char* label;
    std::vector<std::string> path;
    const char* fmt;
  };
  const std::vector<Row> rows = {
      {"build, 1 thread: wall s", {"build_1_thread", "wall_s"}, "%.2f"},
      {"build, 1 thread: peak RSS MB", {"build_1_thread", "peak_rss_mb"}, "%.0f"},
      {"build, 2 threads: wall s", {"build_2_threads", "wall_s"}, "%.2f"},
      {"build, 2 threads: peak RSS MB", {"build_2_threads", "peak_rss_mb"}, "%.0f"},
      {"speed-up of 2 threads", {"speedup_2_threads"}, "%.2f"},
      {"same file for 1 and 2 threads", {"identical_across_threads"}, "%g"},
      {"regions", {"build_2_threads", "regions"}, "%.0f"},
      {"tiles", {"build_2_threads", "tiles"}, "%.0f"},
      {"regions tiled / untiled", {"region_ratio_tiled_untiled"}, "%.4f"},
      {"file bytes per region", {"bytes_per_region"}, "%.1f"},
      {"build of the edited map: wall s", {"build_edited", "wall_s"}, "%.2f"},
      {"update: wall s", {"update", "wall_s"}, "%.2f"},
      {"update: peak RSS MB", {"update", "peak_rss_mb"}, "%.0f"},
      {"update: tiles rebuilt", {"update", "rebuilt_tiles"}, "%.0f"},
      {"update / build of the edited map", {"update", "fraction_of_build"}, "%.3f"},
      {"update = build, byte for byte", {"update", "identical_to_build"}, "%g"},
      {"cold plan: wall s", {"cold_plan", "wall_s"}, "%.3f"},
      {"cold plan: peak RSS MB", {"cold_plan", "peak_rss_mb"}, "%.0f"},
      {"cold locate: wall s", {"cold_locate", "wall_s"}, "%.3f"},
  };
  std::vector<std::string> header{"figure"};
  for (const auto& [name, figures] : tools)
    header.push_back(name);
  TextTable table(header);
  for (const Row& r : rows) {
    std::vector<std::string> line{r.label};
    for (const auto& [name, figures] : tools)
      line.push_back(cell(figures, r.path, r.fmt));
    table.addRow(std::move(line));
  }
  table.print(std::cout);
}

}  // namespace

void registerScaleBench(CLI::App& bench, const GlobalOptions& global) {
  auto args = std::make_shared<ScaleArgs>();
  CLI::App* cmd = bench.add_subcommand(
      "scale",
      "Building-scale figures of one map on child processes: builds on 1 and 2 threads, tiles, "
      "file size, an update, cold queries (docs/benchmarks.md)");
  cmd->add_option("map", args->map, "Map file, read as `voxroad build` reads it")->required();
  cmd->add_option("--edited", args->edited,
                  "The map with a change painted in: `update` to it is timed against a full "
                  "build of it, and their files compared");
  cmd->add_option("--baseline", args->baseline,
                  "Another voxroad executable, run alternately with this one on every step");
  cmd->add_option("--work", args->work, "Folder for the roadmaps and logs")->capture_default_str();
  cmd->add_option("--json", args->json, "Write the figures as JSON");
  cmd->add_flag("--untiled", args->untiled, "Also build untiled, for the tiles' region ratio");
  cmd->add_flag("!--no-single-thread", args->single_thread, "Skip the 1-thread build");
  cmd->add_option("--build-options", args->build_options_text,
                  "Options given to every build and update (map reading, robot, cover), as one "
                  "quoted string: --build-options \"--robot-radius 0.2 --2d\"");
  cmd->callback([args, &global]() {
    std::istringstream words(args->build_options_text);
    for (std::string w; words >> w;)
      args->build_options.push_back(w);
    std::vector<ToolRuns> runs;
    runs.emplace_back(selfExe(), "voxroad", *args, global.quiet);
    if (!args->baseline.empty()) runs.emplace_back(args->baseline, "baseline", *args, global.quiet);
    // Step by step, each tool in turn: on a noisy machine both see the same conditions.
    for (void (ToolRuns::*step)() :
         {&ToolRuns::buildOneThread, &ToolRuns::buildTwoThreads, &ToolRuns::buildUntiled,
          &ToolRuns::buildEdited, &ToolRuns::update, &ToolRuns::coldQueries}) {
      for (ToolRuns& r : runs)
        (r.*step)();
    }
    std::vector<std::pair<std::string, json>> tools{{"voxroad", runs[0].figures()}};
    if (runs.size() > 1) tools.emplace_back("baseline", runs[1].figures());
    printTable(tools);
    if (!args->json.empty()) {
      const std::string name = std::filesystem::path(args->map).stem().string();
      // A child's peak RSS (wait4) includes at least this process's own.
      json out = {{"benchmark", "scale"},
                  {"maps", {name}},
                  {"threads", 2},
                  {"bench_peak_rss_mb", peakRssMb()},
                  {"methods", {}}};
      for (const auto& [tool, figures] : tools)
        out["methods"][tool] = {{"per_map", {{name, figures}}}};
      writeJsonFile(out, args->json);
    }
  });
}

}  // namespace voxroad::cli
