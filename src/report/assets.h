// The page assets of src/report/assets/, built into the library by cmake/embed_asset.cmake
// (src/CMakeLists.txt): each function returns one file's bytes, unchanged.
#pragma once

#include <string_view>

namespace sacrwb::report::assets {

// The replay page: the HTML skeleton, whose lines "@STYLE@" and "@SCRIPT@" are replaced by
// the style sheet and the player script, and whose "@DATA@" is replaced by the replay's JSON.
std::string_view replay_html();
std::string_view replay_css();
std::string_view replay_js();

// The style sheet of the report (report.cpp).
std::string_view report_css();

}  // namespace sacrwb::report::assets
