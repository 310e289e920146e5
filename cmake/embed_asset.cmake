# Turns one file into a C++ source whose function SYMBOL() returns the file's bytes, so a page
# asset (src/report/assets/) is edited as a file of its own and still built into the binary.
# Run at build time: cmake -DINPUT=FILE -DOUTPUT=FILE.cpp -DSYMBOL=NAME -DSOURCE_ROOT=DIR
#   -P embed_asset.cmake
# The bytes are written as a hex array (no escaping rules to get wrong), followed by a NUL that
# the returned view leaves out.
foreach(var INPUT OUTPUT SYMBOL SOURCE_ROOT)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "embed_asset.cmake: -D${var}=... is required")
  endif()
endforeach()

file(READ "${INPUT}" hex HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
# 16 bytes a line (CMake's regular expressions have no {n}).
string(REPEAT "0x[0-9a-f][0-9a-f]," 16 line)
string(REGEX REPLACE "(${line})" "\\1\n    " bytes "${bytes}")
file(RELATIVE_PATH input_name "${SOURCE_ROOT}" "${INPUT}")

file(WRITE "${OUTPUT}.tmp"
"// Generated from ${input_name} by cmake/embed_asset.cmake; edit that file instead.
#include <string_view>

namespace sacrwb::report::assets {
namespace {

const unsigned char kBytes[] = {
    ${bytes}0x00};

}  // namespace

std::string_view ${SYMBOL}() {
  return {reinterpret_cast<const char*>(kBytes), sizeof kBytes - 1};
}

}  // namespace sacrwb::report::assets
")
# Unchanged output keeps its time stamp, so nothing is recompiled for it.
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
