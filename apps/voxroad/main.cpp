// voxroad: roadmaps of convex free-space regions from 3D occupancy maps.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "exit_codes.hpp"
#include "export_commands.hpp"
#include "heap_pages.hpp"
#include "plan_commands.hpp"
#include "voxroad/error.hpp"
#include "voxroad/version.hpp"

int main(int argc, char** argv) {
  voxroad::cli::adviseHugePagesForHeap(voxroad::cli::kAdvisedHeapBytes);
  CLI::App app{"voxroad: convex free-space regions, roadmaps and plans from 3D occupancy maps"};
  app.set_version_flag("--version", std::string("voxroad ") + voxroad::kVersion);
  app.require_subcommand(1);
  app.footer(voxroad::cli::kExitCodesHelp);
  app.fallthrough();  // global flags such as --quiet may follow the subcommand
  voxroad::cli::GlobalOptions global;
  app.add_flag("-q,--quiet", global.quiet, "No progress bars on stderr");
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks (print a table, optionally JSON)");
  bench->require_subcommand(1);
  bench->fallthrough();
  voxroad::cli::registerCorridorCommands(app, *bench, global);
  voxroad::cli::registerRoadmapCommands(app, *bench, global);
  voxroad::cli::registerScaleBench(*bench, global);
  voxroad::cli::registerExportCommands(app, global);
  voxroad::cli::registerPlanCommands(app, *bench, global);
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command's own outcome (plan: no path)
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every other command-line error is bad input.
    return app.exit(e) == 0 ? voxroad::cli::kExitOk : voxroad::cli::kExitBadInput;
  } catch (const voxroad::InputError& e) {
    std::fprintf(stderr, "voxroad: error: %s\n", e.what());
    return voxroad::cli::kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "voxroad: error: %s\n", e.what());
    return voxroad::cli::kExitInternalError;
  }
  return 0;
}
