#include "sacrwb/core/files.h"

#include <filesystem>
#include <fstream>

#include "sacrwb/core/error.h"

namespace sacrwb {

void write_text_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw Error(tmp + ": cannot write");
    out << text;
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace sacrwb
