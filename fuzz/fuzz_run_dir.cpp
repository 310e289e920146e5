// A run directory's own files as `eval --run`, `export` and `train --resume` read them before
// LibTorch sees a byte: the checkpoint container (header, version, length, checksums) and
// metrics.csv, which a resume trims to the checkpoint's episodes. The archive inside is
// fuzz_archive's; the config, fuzz_config's. Every failure must be an InputError (exit 2).
//
// Input: one flags byte (bits 0-2: the episodes a resume keeps), a 4-byte little-endian length
// and that many bytes of metrics.csv, then the checkpoint file.
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "sacrwb/core/checkpoint_file.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/training_log.h"

namespace fs = std::filesystem;
using namespace sacrwb;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path dir = [] {
    const fs::path d =
        fs::temp_directory_path() / ("sacrwb-fuzz-run-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  if (size < 5) return 0;
  const std::int64_t keep = data[0] & 7;
  std::size_t metrics_len = 0;
  for (int i = 0; i < 4; ++i) metrics_len |= static_cast<std::size_t>(data[1 + i]) << (8 * i);
  const std::string_view rest(reinterpret_cast<const char*>(data) + 5, size - 5);
  metrics_len = std::min(metrics_len, rest.size());
  const std::string metrics(rest.substr(0, metrics_len));
  const std::string_view file = rest.substr(metrics_len);

  // metrics.csv: read, and trimmed as a resume trims it; a log that reads must still read
  // after the trim, with no more rows than it keeps.
  const fs::path metrics_path = dir / "metrics.csv";
  std::ofstream(metrics_path, std::ios::binary | std::ios::trunc) << metrics;
  bool log_reads = true;
  try {
    read_training_log(metrics_path.string());
  } catch (const InputError&) {
    log_reads = false;
  }
  if (metrics.find('\n') != std::string::npos) {
    truncate_training_log(metrics_path.string(), keep);
    if (log_reads &&
        read_training_log(metrics_path.string()).episodes.size() > static_cast<std::size_t>(keep))
      std::abort();
  }

  // checkpoint.pt: what passes the container's checks is exactly what was packed.
  try {
    const std::string_view payload = unpack_checkpoint(file, "checkpoint.pt");
    if (pack_checkpoint(payload) != file) std::abort();
  } catch (const InputError&) {
  }
  return 0;
}
