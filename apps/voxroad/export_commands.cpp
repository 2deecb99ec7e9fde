// `voxroad export`.
#include "export_commands.hpp"
#include "map_input.hpp"
#include "option_alias.hpp"
#include "plan_commands.hpp"
#include "roadmap_points.hpp"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "voxroad/error.hpp"
#include "voxroad/export/common.hpp"
#include "voxroad/export/drake.hpp"
#include "voxroad/export/graph_files.hpp"
#include "voxroad/export/html.hpp"
#include "voxroad/export/mesh.hpp"
#include "voxroad/export/png.hpp"
#include "voxroad/export/svg.hpp"
#include "voxroad/io/path_csv.hpp"
#include "voxroad/plan/region_corridor.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"

namespace voxroad::cli {
namespace {

struct ExportArgs {
  std::string roadmap;
  std::string format;
  std::string out;
  double height_m = 0.0;
  std::string edges;
  std::string path_csv;
  bool path_regions_only = false;
  bool ascii = false;
  std::size_t max_boxes = HtmlOptions{}.max_boxes;
  double opacity = HtmlOptions{}.region_opacity;
  double clip_m = 0.0;
  bool no_edges = false;
  bool corridor = false;
  std::vector<double> from;
  std::vector<double> to;
  int hops = 1;
};

// Rejects an option given for a format it does not apply to.
void requireFormat(const CLI::Option* option, const std::string& format,
                   const std::vector<std::string>& wanted) {
  if (option->count() == 0) return;
  std::string names;
  for (const std::string& w : wanted) {
    if (format == w) return;
    names += (names.empty() ? "" : " or ") + w;
  }
  throwInputError(option->get_name(), " applies to --format ", names, " only (got --format ",
                  format, ")");
}

}  // namespace

void registerExportCommands(CLI::App& app, const GlobalOptions&) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand("export",
                                     "Write a roadmap for other tools: Drake YAML, PLY/OBJ mesh, "
                                     "GraphML/DOT, SVG/PNG slice, HTML 3D view");
  cmd->add_option("roadmap", args->roadmap, "Roadmap file (.vrm)")->required();
  cmd->add_option("-f,--format", args->format,
                  "drake | ply | obj | graphml | dot | svg | png | html")
      ->required()
      ->check(CLI::IsMember({"drake", "ply", "obj", "graphml", "dot", "svg", "png", "html"}));
  cmd->add_option("-o,--output", args->out, "File to write")->required();
  CLI::Option* height = cmd->add_option("--slice-z", args->height_m,
                                        "svg, png: height z of the slice (m; default: mid-map)");
  CLI::Option* old_height = addOldSpelling(*cmd, "--height", args->height_m, height);
  CLI::Option* edges = cmd->add_option(
      "--edges", args->edges, "drake: edges JSON to write (default: OUTPUT with .edges.json)");
  CLI::Option* path =
      cmd->add_option("--path", args->path_csv, "svg, png, html: path CSV (x,y,z) to draw");
  CLI::Option* path_only =
      cmd->add_flag("--path-regions-only", args->path_regions_only,
                    "svg, png, html: only the regions along --path (html: a checkbox on the page "
                    "switches back to all)")
          ->needs(path);
  CLI::Option* ascii = cmd->add_flag("--ascii", args->ascii, "ply: ASCII instead of binary");
  CLI::Option* max_boxes =
      cmd->add_option("--max-boxes", args->max_boxes,
                      "html: most boxes (x runs of exposed occupied voxels) to draw (default " +
                          std::to_string(args->max_boxes) + "; 0: none)");
  CLI::Option* opacity = cmd->add_option("--opacity", args->opacity,
                                         "html, svg, png: region opacity 0..1 (html default " +
                                             formatNumber(args->opacity) + ", svg and png " +
                                             formatNumber(SvgOptions{}.fill_opacity) + ")");
  CLI::Option* clip = cmd->add_option("--clip-height", args->clip_m,
                                      "html: initial cut height z (m; default: none)");
  CLI::Option* no_edges =
      cmd->add_flag("--no-edges", args->no_edges, "html: do not outline the regions");
  CLI::Option* corridor = cmd->add_flag(
      "--corridor", args->corridor,
      "drake: only the regions of the path --from -> --to (as `plan` finds it) and their "
      "--hops neighbours, with the edges among them: a graph-of-convex-sets problem's size");
  CLI::Option* from =
      cmd->add_option("--from", args->from, std::string("--corridor: start ") + kPointHelp)
          ->expected(2, 3)
          ->needs(corridor);
  CLI::Option* to = cmd->add_option("--to", args->to, std::string("--corridor: goal ") + kPointHelp)
                        ->expected(2, 3)
                        ->needs(corridor);
  cmd->add_option("--hops", args->hops,
                  "--corridor: also the regions this many edges away from the path's")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber)
      ->needs(corridor);
  corridor->needs(from)->needs(to);
  cmd->callback([args, height, old_height, edges, path, path_only, ascii, max_boxes, opacity, clip,
                 no_edges, corridor]() {
    const std::string& format = args->format;
    requireFormat(height, format, {"svg", "png"});
    requireFormat(old_height, format, {"svg", "png"});
    const bool slice_given = height->count() + old_height->count() > 0;
    requireFormat(path, format, {"svg", "png", "html"});
    requireFormat(path_only, format, {"svg", "png", "html"});
    requireFormat(edges, format, {"drake"});
    requireFormat(ascii, format, {"ply"});
    requireFormat(max_boxes, format, {"html"});
    requireFormat(opacity, format, {"html", "svg", "png"});
    requireFormat(clip, format, {"html"});
    requireFormat(no_edges, format, {"html"});
    requireFormat(corridor, format, {"drake"});
    refuseOverwritingInput(args->roadmap, args->out, "-o");
    // The Drake files hold polytopes and edges only: the grids are not loaded.
    const Roadmap rm =
        format == "drake"
            ? loadForQueries(args->roadmap, {{"--from", args->from}, {"--to", args->to}})
            : loadRoadmap(args->roadmap);
    const double z_lo = rm.frame().cornerM().z();
    const double z_hi = rm.frame().maxCornerM().z();
    if (slice_given && !(args->height_m >= z_lo && args->height_m <= z_hi)) {
      throwInputError("--slice-z ", args->height_m, " is outside the map's z range [", z_lo, ", ",
                      z_hi, "] m");
    }
    std::string also;
    std::size_t written_regions = rm.regions().size();
    std::size_t written_edges = boost::num_edges(rm.graph());
    if (format == "drake") {
      DrakeOptions options;
      options.edges_path =
          args->edges.empty()
              ? std::filesystem::path(args->out).replace_extension(".edges.json").string()
              : args->edges;
      std::optional<RegionCorridor> c;
      if (args->corridor) {
        const PlanResult r = checkedPlan(rm, pointOf(rm, args->from, "--from"),
                                         pointOf(rm, args->to, "--to"), commandPlannerOptions());
        requireSolved(r);
        c = corridorOfPlan(rm, r, args->hops);
        options.regions = c->regions;
      }
      writeDrake(rm, args->out, options);
      also = options.edges_path;
      if (c) {
        const auto on_path = std::count(c->hops.begin(), c->hops.end(), 0);
        std::cout << "corridor: " << c->regions.size() << " of " << rm.regions().size()
                  << " regions, " << on_path << " on the path and the others within " << args->hops
                  << (args->hops == 1 ? " hop" : " hops") << " of it\n";
        written_regions = c->regions.size();
        written_edges = c->edges.size();
      }
    } else if (format == "ply") {
      PlyOptions options;
      options.binary = !args->ascii;
      writePly(rm, args->out, options);
    } else if (format == "obj") {
      writeObj(rm, args->out);
      also = objMaterialPath(args->out);
    } else if (format == "graphml") {
      writeGraphml(rm, args->out);
    } else if (format == "dot") {
      writeDot(rm, args->out);
    } else if (format == "html") {
      HtmlOptions options;
      options.region_opacity = args->opacity;
      options.show_voxels = args->max_boxes > 0;
      options.max_boxes = args->max_boxes;
      options.region_edges = !args->no_edges;
      if (clip->count() > 0) options.clip_z_m = args->clip_m;
      if (!args->path_csv.empty()) options.path_m = readPathCsv(args->path_csv);
      options.path_regions_only = args->path_regions_only;
      writeHtml(rm, args->out, options);
    } else if (format == "png") {
      PngOptions options;
      if (opacity->count() > 0) options.fill_opacity = args->opacity;
      if (slice_given) options.z_m = args->height_m;
      if (!args->path_csv.empty()) options.path_m = readPathCsv(args->path_csv);
      options.path_regions_only = args->path_regions_only;
      writePng(rm, args->out, options);
    } else {
      SvgOptions options;
      if (opacity->count() > 0) options.fill_opacity = args->opacity;
      if (slice_given) options.z_m = args->height_m;
      if (!args->path_csv.empty()) options.path_m = readPathCsv(args->path_csv);
      options.path_regions_only = args->path_regions_only;
      writeSvg(rm, args->out, options);
    }
    // Meshes hold the regions only; the other formats hold the edges too.
    const bool has_edges = format != "ply" && format != "obj";
    std::cout << "wrote " << args->out << (also.empty() ? "" : " and " + also) << " ("
              << written_regions << " regions"
              << (has_edges ? ", " + std::to_string(written_edges) + " edges" : "") << ")"
              << std::endl;
  });
}

}  // namespace voxroad::cli
