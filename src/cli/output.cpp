#include "output.h"

#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

namespace sacrwb::cli {

std::string format_number(double v) {
  std::ostringstream os;
  if (std::isfinite(v) && std::fabs(v - std::round(v)) < 1e-9 && std::fabs(v) < 1e15)
    os << static_cast<long long>(std::llround(v));
  else
    os << std::fixed << std::setprecision(3) << v;
  return os.str();
}

void print_table(std::ostream& out, const std::vector<std::string>& columns,
                 const std::vector<Row>& rows) {
  // Metrics down, one column per row (controller); keys from the first row.
  if (rows.empty()) return;
  std::size_t key_w = 6;
  for (const auto& [k, v] : rows.front()) key_w = std::max(key_w, k.size());
  std::vector<std::size_t> w(columns.size(), 10);
  for (std::size_t c = 0; c < columns.size(); ++c) {
    w[c] = std::max(w[c], columns[c].size());
    for (const auto& [k, v] : rows[c]) w[c] = std::max(w[c], format_number(v).size());
  }
  out << std::left << std::setw(static_cast<int>(key_w)) << "metric";
  for (std::size_t c = 0; c < columns.size(); ++c)
    out << "  " << std::right << std::setw(static_cast<int>(w[c])) << columns[c];
  out << "\n";
  for (std::size_t r = 0; r < rows.front().size(); ++r) {
    out << std::left << std::setw(static_cast<int>(key_w)) << rows.front()[r].first;
    for (std::size_t c = 0; c < columns.size(); ++c)
      out << "  " << std::right << std::setw(static_cast<int>(w[c]))
          << format_number(rows[c][r].second);
    out << "\n";
  }
}

namespace {

nlohmann::ordered_json object_of(const Row& numbers,
                                 const std::vector<std::pair<std::string, std::string>>& strings) {
  nlohmann::ordered_json j;
  for (const auto& [k, v] : strings) j[k] = v;
  for (const auto& [k, v] : numbers) {
    if (!std::isfinite(v))
      j[k] = nullptr;
    else if (std::fabs(v - std::round(v)) < 1e-9 && std::fabs(v) < 1e15)
      j[k] = std::llround(v);
    else
      j[k] = v;
  }
  return j;
}

}  // namespace

std::string to_json(const Row& numbers,
                    const std::vector<std::pair<std::string, std::string>>& strings) {
  return object_of(numbers, strings).dump();
}

std::string to_json(const Row& numbers,
                    const std::vector<std::pair<std::string, std::string>>& strings,
                    const std::string& array_key, const std::vector<Row>& array) {
  nlohmann::ordered_json j = object_of(numbers, strings);
  j[array_key] = nlohmann::ordered_json::array();
  for (const Row& r : array) j[array_key].push_back(object_of(r, {}));
  return j.dump();
}

}  // namespace sacrwb::cli
