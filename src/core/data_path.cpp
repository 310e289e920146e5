#include "sacrwb/core/data_path.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace sacrwb {
namespace fs = std::filesystem;
namespace {

// From the folder of the binary that holds this code to its prefix's data folder: the CLI is
// PREFIX/bin/sacrwb, the Python module PREFIX/lib/python3/dist-packages/sacrwb*.so (a Debian
// prefix) or PREFIX/lib/python3.X/site-packages/sacrwb*.so (a virtual environment).
constexpr const char* kToDataFolder[] = {"../share/sacrwb", "../../../share/sacrwb"};

bool present(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

// The folders of the binary holding this function (the CLI, or the Python module loaded into
// an interpreter) and of the running program, symbolic links resolved.
std::vector<fs::path> binary_folders() {
  std::vector<fs::path> out;
  auto add = [&](const fs::path& file) {
    std::error_code ec;
    const fs::path real = fs::canonical(file, ec);
    if (ec) return;
    const fs::path dir = real.parent_path();
    for (const fs::path& d : out)
      if (d == dir) return;
    out.push_back(dir);
  };
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&binary_folders), &info) != 0 && info.dli_fname &&
      fs::path(info.dli_fname).is_absolute())
    add(info.dli_fname);
  add("/proc/self/exe");
  return out;
}

}  // namespace

std::vector<std::string> data_search_path() {
  std::vector<std::string> out;
  if (const char* env = std::getenv(kDataPathVariable)) {
    std::string folders(env);
    std::size_t start = 0;
    while (start <= folders.size()) {
      const std::size_t end = std::min(folders.find(':', start), folders.size());
      if (end > start) out.push_back(folders.substr(start, end - start));
      start = end + 1;
    }
  }
  for (const fs::path& dir : binary_folders())
    for (const char* rel : kToDataFolder) {
      const fs::path data = (dir / rel).lexically_normal();
      if (present(data) && std::find(out.begin(), out.end(), data.string()) == out.end())
        out.push_back(data.string());
    }
  return out;
}

std::string find_data(const std::string& path) {
  if (path.empty() || present(path) || fs::path(path).is_absolute()) return path;
  for (const std::string& folder : data_search_path()) {
    const fs::path candidate = fs::path(folder) / path;
    if (present(candidate)) return candidate.string();
  }
  return path;
}

std::string data_search_note(const std::string& path) {
  if (path.empty() || fs::path(path).is_absolute()) return "";
  std::string out = " (looked in: the working directory";
  for (const std::string& folder : data_search_path()) out += ", " + folder;
  return out + "; " + kDataPathVariable + " adds folders)";
}

}  // namespace sacrwb
