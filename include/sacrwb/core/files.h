// Writing files so that a crash or a full disk never leaves a half-written one: a temporary file
// next to the target, written and synced in full, then renamed over it.
#pragma once

#include <string>

namespace sacrwb {

// Writes `bytes` to `path` atomically: on any failure (no space, a file-size limit, a kill) the
// previous file at `path`, if any, is left as it was, and the temporary file is removed. Throws
// Error naming the file and the system's reason.
void write_file_atomically(const std::string& path, const std::string& bytes);
inline void write_text_atomically(const std::string& path, const std::string& text) {
  write_file_atomically(path, text);
}

// The whole file. Throws InputError naming the file when it cannot be read.
std::string read_file(const std::string& path);

}  // namespace sacrwb
