// Printing metrics as an aligned table or one JSON object.
#pragma once

#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace sacrwb::cli {

using Row = std::vector<std::pair<std::string, double>>;

// Integral values print without decimals; others with 3 significant decimals.
std::string format_number(double v);
void print_table(std::ostream& out, const std::vector<std::string>& columns,
                 const std::vector<Row>& rows);
// One JSON object from numeric items and string items.
std::string to_json(const Row& numbers,
                    const std::vector<std::pair<std::string, std::string>>& strings);
// The same with one more key holding an array of numeric objects.
std::string to_json(const Row& numbers,
                    const std::vector<std::pair<std::string, std::string>>& strings,
                    const std::string& array_key, const std::vector<Row>& array);

}  // namespace sacrwb::cli
