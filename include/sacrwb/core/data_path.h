// Where the shipped models and configs are found once sacrwb is installed (docs/install.md).
// A relative input path (`--run models/safe-sac`, `--config configs/quick.toml`, a run of
// `compare.runs`, a demand CSV) is read as given when it exists from the working directory, as
// in a checkout; otherwise it is looked up in each folder of the search path, in order:
//   1. every folder of the environment variable SACRWB_DATA_PATH (colon-separated);
//   2. the installed data folder, share/sacrwb of the prefix the running binary was installed
//      into (PREFIX/bin/sacrwb, or the Python module in PREFIX/lib/python3*/*-packages).
#pragma once

#include <string>
#include <vector>

namespace sacrwb {

// The environment variable of the search path's first folders.
inline constexpr const char* kDataPathVariable = "SACRWB_DATA_PATH";

// The folders searched, in order (those of the installed prefix only when they exist).
std::vector<std::string> data_search_path();

// `path` when it exists, is absolute or is empty; else the first search-path folder's
// `folder/path` that exists; else `path` unchanged (the reader then reports it missing, with
// data_search_note).
std::string find_data(const std::string& path);

// For an error about a missing relative `path`: " (looked in: the working directory, A, B)";
// "" for an absolute path.
std::string data_search_note(const std::string& path);

}  // namespace sacrwb
