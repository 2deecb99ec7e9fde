// Number checks for command-line options. CLI11's NonNegativeNumber and PositiveNumber print
// the whole double range ("not in range 0 to 1797693...") when they fail; these name the rule.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <string>

namespace voxroad::cli {

/// A check that the option's value is a finite number that passes `accept`, else the message
/// "must be <rule>, got <text>".
template <typename Accept>
CLI::Validator numberCheck(const std::string& rule, Accept accept) {
  // The empty description keeps --help's type column short ("FLOAT", not the rule).
  return CLI::Validator(
      [rule, accept](std::string& text) -> std::string {
        try {
          std::size_t used = 0;
          const double value = std::stod(text, &used);
          if (used == text.size() && std::isfinite(value) && accept(value)) return "";
        } catch (const std::exception&) {
        }
        return "must be " + rule + ", got " + text;
      },
      "");
}

/// Finite and >= 0.
inline CLI::Validator nonNegative() {
  return numberCheck("a finite number >= 0", [](double v) { return v >= 0.0; });
}

/// Finite and > 0.
inline CLI::Validator positive() {
  return numberCheck("a finite number > 0", [](double v) { return v > 0.0; });
}

}  // namespace voxroad::cli
