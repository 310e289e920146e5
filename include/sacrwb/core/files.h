// Writing files so that a crash never leaves a half-written one: a temporary file next to the
// target, then a rename over it.
#pragma once

#include <string>

namespace sacrwb {

// Writes `text` to `path` atomically. Throws Error naming the file when it cannot be written.
void write_text_atomically(const std::string& path, const std::string& text);

}  // namespace sacrwb
