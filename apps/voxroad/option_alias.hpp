// Old spellings of renamed options: they keep working, hidden from --help, with a note on
// stderr that names the new spelling.
#pragma once

#include <CLI/CLI.hpp>
#include <iostream>
#include <string>

namespace voxroad::cli {

/// Adds `old_name` to `cmd` as a hidden option writing `variable` (the variable of `current`,
/// which it excludes). Returns it, so that callers can count both.
template <class T>
CLI::Option* addOldSpelling(CLI::App& cmd, const std::string& old_name, T& variable,
                            CLI::Option* current) {
  const std::string note = "voxroad: note: " + cmd.get_name() + " " + old_name +
                           " is now spelled " + current->get_name() + "\n";
  CLI::Option* old = cmd.add_option(old_name, variable)
                         ->group("")
                         ->excludes(current)
                         ->each([note](const std::string&) { std::cerr << note; });
  old->expected(current->get_expected_min(), current->get_expected_max());
  return old;
}

}  // namespace voxroad::cli
