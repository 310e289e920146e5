// The replay page writer on hand-made frames: the embedded assets are the files of
// src/report/assets/ byte for byte, the page is those assets with the data pasted in, and the
// data is the documented integer JSON (docs/replay.md). Recording is tested in
// tests/experiment/replay_test.cpp.
#include "sacrwb/report/replay_page.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "report/assets.h"
#include "sacrwb/core/error.h"

namespace sacrwb::report {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kDataOpen = "<script type=\"application/json\" id=\"replay-data\">";

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::size_t count(std::string_view text, std::string_view what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string_view::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

// Two frames, one vehicle in both and one in the second only; the controller's name would end
// the data's <script> element if it were pasted unescaped.
Replay two_frames() {
  Replay rep;
  rep.controller = "fcfs</script><b>";
  rep.demand = "medium";
  rep.layout = "dedicated";
  rep.seed = 7;
  rep.decision_interval_s = 1.0;
  ReplayVehicle a;
  a.id = 3;
  a.movement = 1;
  a.x_m = 1.234;
  a.y_m = -20.5;
  a.heading_rad = 0.5;
  a.length_m = 5.0;
  a.width_m = 2.0;
  a.acc_mps2 = -1.5;
  a.controlled = true;
  ReplayFrame f1;
  f1.time_s = 1.0;
  f1.vehicles = {a};
  ReplayFrame f2 = f1;
  f2.time_s = 2.0;
  f2.awt_s = 0.25;
  f2.queued_veh = 1;
  f2.crossed = 4;
  f2.collisions = 1;
  ReplayVehicle b = a;
  b.id = 9;
  b.movement = 2;
  b.length_m = 4.5;
  b.controlled = false;
  f2.vehicles.push_back(b);
  rep.frames = {f1, f2};
  return rep;
}

// The JSON between the data element's tags.
json embedded_data(const std::string& html) {
  const auto open = html.find(kDataOpen);
  EXPECT_NE(open, std::string::npos);
  const auto begin = open + std::string(kDataOpen).size();
  return json::parse(html.substr(begin, html.find("</script>", begin) - begin));
}

TEST(ReplayPage, EmbeddedAssetsAreTheFilesByteForByte) {
  const fs::path dir = SACRWB_ASSETS_DIR;
  EXPECT_EQ(assets::replay_html(), slurp(dir / "replay.html"));
  EXPECT_EQ(assets::replay_css(), slurp(dir / "replay.css"));
  EXPECT_EQ(assets::replay_js(), slurp(dir / "replay.js"));
  EXPECT_EQ(assets::report_css(), slurp(dir / "report.css"));
  EXPECT_GT(assets::replay_js().size(), 1000u);
}

TEST(ReplayPage, AssetsHoldEachPlaceholderOnceAndNothingThatEndsTheirElement) {
  const std::string_view html = assets::replay_html();
  EXPECT_EQ(count(html, "\n@STYLE@\n"), 1u);
  EXPECT_EQ(count(html, "\n@SCRIPT@\n"), 1u);
  EXPECT_EQ(count(html, "@DATA@"), 1u);
  for (const std::string_view part : {assets::replay_css(), assets::replay_js()}) {
    EXPECT_EQ(count(part, "@"), 0u);
    EXPECT_EQ(count(part, "</"), 0u);
    ASSERT_FALSE(part.empty());
    EXPECT_EQ(part.back(), '\n');
  }
}

TEST(ReplayPage, IsTheAssetsWithTheDataPastedIn) {
  const Replay rep = two_frames();
  const std::string page = replay_html(rep);
  for (const char* placeholder : {"@STYLE@", "@SCRIPT@", "@DATA@"})
    EXPECT_EQ(page.find(placeholder), std::string::npos) << placeholder;
  EXPECT_EQ(count(page, std::string("<style>\n") + std::string(assets::replay_css()) + "</style>"),
            1u);
  EXPECT_EQ(count(page, std::string("<script>\n") + std::string(assets::replay_js()) + "</script>"),
            1u);
  EXPECT_EQ(count(page, std::string(kDataOpen) + replay_json(rep) + "</script>\n"), 1u);
  // Everything but the pasted parts is the skeleton, in order.
  EXPECT_EQ(page.size(),
            assets::replay_html().size() - std::string("@STYLE@\n@SCRIPT@\n@DATA@").size() +
                assets::replay_css().size() + assets::replay_js().size() + replay_json(rep).size());
  EXPECT_EQ(page.rfind("<!DOCTYPE html>\n", 0), 0u);
  EXPECT_EQ(page.substr(page.size() - 8), "</html>\n");
}

TEST(ReplayPage, DataIsIntegersInTheDocumentedUnits) {
  const Replay rep = two_frames();
  const std::string page = replay_html(rep);
  EXPECT_EQ(page.find("fcfs</script>"), std::string::npos);
  const json d = embedded_data(page);
  EXPECT_EQ(d["format"], "sacrwb-replay-1");
  EXPECT_EQ(d["controller"], rep.controller);
  EXPECT_EQ(d["seed"], 7);
  EXPECT_EQ(d["decision_interval"], 100);       // cs
  EXPECT_EQ(d["geometry"]["lane_width"], 350);  // cm
  EXPECT_EQ(d["geometry"]["control"], 3000);
  // Vehicles once each: id, movement, length, width (cm).
  EXPECT_EQ(d["vehicles"], json::parse("[[3,1,500,200],[9,2,450,200]]"));
  ASSERT_EQ(d["frames"].size(), 2u);
  // time, awt (cs), queued, crossed, collisions, then id, x, y (cm), heading (mrad),
  // acc (cm/s^2), controlled per vehicle.
  EXPECT_EQ(d["frames"][0], json::parse("[100,0,0,0,0,[3,123,-2050,500,-150,1]]"));
  EXPECT_EQ(d["frames"][1],
            json::parse("[200,25,1,4,1,[3,123,-2050,500,-150,1,9,123,-2050,500,-150,0]]"));
}

TEST(ReplayPage, WrittenWholeOrAConfigError) {
  std::string pattern = (fs::temp_directory_path() / "sacrwb-replay-page-XXXXXX").string();
  ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
  const fs::path dir = pattern;
  const Replay rep = two_frames();
  const std::size_t bytes = write_replay_page(rep, (dir / "r.html").string());
  EXPECT_EQ(bytes, fs::file_size(dir / "r.html"));
  EXPECT_EQ(slurp(dir / "r.html"), replay_html(rep));
  EXPECT_THROW(write_replay_page(rep, (dir / "no" / "r.html").string()), ConfigError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sacrwb::report
