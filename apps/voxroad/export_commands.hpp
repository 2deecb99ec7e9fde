// `voxroad export`: a roadmap as Drake YAML, PLY / OBJ meshes, GraphML / DOT graphs or an SVG
// slice (docs/exports.md).
#pragma once

#include <CLI/CLI.hpp>

#include "commands.hpp"

namespace voxroad::cli {

/// `voxroad export ROADMAP.vrm --format drake|ply|obj|graphml|dot|svg -o FILE [--height Z]
/// [--edges FILE] [--path CSV] [--ascii]`.
void registerExportCommands(CLI::App& app, const GlobalOptions& global);

}  // namespace voxroad::cli
