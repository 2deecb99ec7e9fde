// Aggregates over maps (mean / median / max / std with n-1) and a plain text table writer.
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

namespace voxroad::cli {

struct Aggregate {
  double mean = 0.0;
  double median = 0.0;
  double max = 0.0;
  double std = 0.0;  ///< sample standard deviation (n - 1); 0 for fewer than two values
  double total = 0.0;
};

Aggregate aggregate(const std::vector<double>& values);
double median(std::vector<double> values);

/// {"mean", "max", "std"} plus "median" / "total" when asked.
nlohmann::json toJson(const Aggregate& a, bool with_median = false, bool with_total = false);

/// A fixed-width text table: the first column left-aligned, the others right-aligned.
class TextTable {
 public:
  explicit TextTable(std::vector<std::string> header) : header_(std::move(header)) {}
  void addRow(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  void print(std::ostream& out) const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

/// printf-style formatting into a std::string.
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace voxroad::cli
