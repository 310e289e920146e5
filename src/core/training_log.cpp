#include "sacrwb/core/training_log.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <type_traits>

#include "sacrwb/core/csv.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/files.h"

namespace sacrwb {
namespace {

template <class T>
using Plain = std::remove_cv_t<std::remove_reference_t<T>>;

}  // namespace

EpisodeRecord::Maybe EpisodeRecord::value(const std::string& column) const {
  Maybe out;
  bool found = false;
  columns(*this, [&](const char* name, const auto& member) {
    if (found || column != name) return;
    found = true;
    using T = Plain<decltype(member)>;
    if constexpr (std::is_same_v<T, Maybe>)
      out = member;
    else
      out = static_cast<double>(member);
  });
  if (!found) throw Error("metrics.csv: no column '" + column + "'");
  return out;
}

const std::vector<std::string>& training_log_columns() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    const EpisodeRecord r;
    EpisodeRecord::columns(r, [&](const char* name, const auto&) { out.emplace_back(name); });
    return out;
  }();
  return names;
}

bool TrainingLog::has(const std::string& column) const {
  return std::find(columns.begin(), columns.end(), column) != columns.end();
}

TrainingLogWriter::TrainingLogWriter(const std::string& path) {
  const bool new_file = !std::filesystem::exists(path);
  csv_ = std::make_unique<CsvWriter>(path, /*append=*/!new_file);
  if (new_file) csv_->header(training_log_columns());
}

TrainingLogWriter::~TrainingLogWriter() = default;

void TrainingLogWriter::write(const EpisodeRecord& r) {
  CsvWriter& csv = *csv_;
  EpisodeRecord::columns(r, [&](const char*, const auto& member) {
    using T = Plain<decltype(member)>;
    if constexpr (std::is_same_v<T, EpisodeRecord::Maybe>) {
      if (member)
        csv << *member;
      else
        csv << "";
    } else if constexpr (std::is_same_v<T, std::int64_t>) {
      csv << static_cast<long long>(member);
    } else {
      csv << member;
    }
  });
  csv.end_row();
  csv.flush();
}

TrainingLog read_training_log(const std::string& path) {
  const CsvTable t = read_csv(path);
  TrainingLog log;
  log.path = path;
  const EpisodeRecord blank;
  EpisodeRecord::columns(blank, [&](const char* name, const auto&) {
    if (t.column(name) >= 0) log.columns.emplace_back(name);
  });
  log.episodes.resize(t.rows.size());
  for (std::size_t row = 0; row < t.rows.size(); ++row) {
    EpisodeRecord::columns(log.episodes[row], [&](const char* name, auto& member) {
      const int col = t.column(name);
      if (col < 0) return;
      using T = Plain<decltype(member)>;
      const bool empty = t.rows[row][static_cast<std::size_t>(col)].empty();
      if constexpr (std::is_same_v<T, EpisodeRecord::Maybe>) {
        if (!empty) member = parse_csv_number(t, row, col);
      } else {
        if (empty)
          throw InputError(path + ":" + std::to_string(t.row_lines[row]) + ": column '" + name +
                           "' is empty");
        const double v = parse_csv_number(t, row, col);
        if constexpr (std::is_integral_v<T>) {
          // Counts: whole and within range (a cast of anything else is undefined).
          if (v != std::floor(v) || !(std::fabs(v) < 9.2e18))
            throw InputError(path + ":" + std::to_string(t.row_lines[row]) + ": column '" + name +
                             "': expected a whole count, got " +
                             t.rows[row][static_cast<std::size_t>(col)]);
        }
        member = static_cast<T>(v);
      }
    });
  }
  return log;
}

void truncate_training_log(const std::string& path, std::int64_t episodes) {
  const std::string text = read_file(path);
  // Keeps what read_csv skips, the header, and rows 1..episodes, each whole: a row cut short by
  // a kill (no newline, too few cells) or one past the checkpoint is dropped.
  // A byte-order mark is kept, and read past as read_csv does: a line holding only it is blank.
  static constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";
  const bool bom = std::string_view(text).substr(0, kUtf8Bom.size()) == kUtf8Bom;
  std::string kept = bom ? std::string(kUtf8Bom) : std::string();
  std::size_t columns = 0;  // 0: no header yet
  std::int64_t next = 1;
  for (std::size_t at = bom ? kUtf8Bom.size() : 0; at < text.size();) {
    std::size_t eol = text.find('\n', at);
    const bool whole_line = eol != std::string::npos;
    if (!whole_line) eol = text.size();
    const std::string line = text.substr(at, eol - at);
    at = eol + 1;
    if (line.empty() || line[0] == '#' || line.find_first_not_of(" \t\r,") == std::string::npos) {
      kept += line + "\n";
      continue;
    }
    const std::size_t cells =
        static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
    if (columns == 0) {
      columns = cells;
      kept += line + "\n";
      continue;
    }
    std::int64_t ep = 0;
    const auto [p, ec] = std::from_chars(line.data(), line.data() + line.size(), ep);
    const bool whole_row = whole_line && ec == std::errc() && p != line.data() + line.size() &&
                           *p == ',' && cells == columns;
    if (!whole_row || ep != next || ep > episodes) break;
    kept += line + "\n";
    ++next;
  }
  write_text_atomically(path, kept);
}

}  // namespace sacrwb
