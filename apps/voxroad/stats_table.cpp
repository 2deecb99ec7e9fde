#include "stats_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <numeric>

namespace voxroad::cli {

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

Aggregate aggregate(const std::vector<double>& values) {
  Aggregate a;
  if (values.empty()) return a;
  a.total = std::accumulate(values.begin(), values.end(), 0.0);
  a.mean = a.total / static_cast<double>(values.size());
  a.max = *std::max_element(values.begin(), values.end());
  a.median = median(values);
  if (values.size() > 1) {
    double ss = 0.0;
    for (double v : values)
      ss += (v - a.mean) * (v - a.mean);
    a.std = std::sqrt(ss / static_cast<double>(values.size() - 1));
  }
  return a;
}

nlohmann::json toJson(const Aggregate& a, bool with_median, bool with_total) {
  nlohmann::json j = {{"mean", a.mean}, {"max", a.max}, {"std", a.std}};
  if (with_median) j["median"] = a.median;
  if (with_total) j["total"] = a.total;
  return j;
}

void TextTable::print(std::ostream& out) const {
  std::vector<std::size_t> width(header_.size(), 0);
  auto widen = [&](const std::vector<std::string>& row) {
    for (std::size_t i = 0; i < row.size() && i < width.size(); ++i) {
      width[i] = std::max(width[i], row[i].size());
    }
  };
  widen(header_);
  for (const auto& r : rows_)
    widen(r);
  auto line = [&](const std::vector<std::string>& row) {
    for (std::size_t i = 0; i < width.size(); ++i) {
      const std::string cell = i < row.size() ? row[i] : "";
      const std::string pad(width[i] - cell.size(), ' ');
      out << (i == 0 ? cell + pad : pad + cell) << (i + 1 < width.size() ? "  " : "\n");
    }
  };
  line(header_);
  std::size_t total = 0;
  for (std::size_t w : width)
    total += w + 2;
  out << std::string(total - 2, '-') << "\n";
  for (const auto& r : rows_)
    line(r);
}

std::string format(const char* fmt, ...) {
  char buf[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof(buf), fmt, args);
  va_end(args);
  return buf;
}

}  // namespace voxroad::cli
