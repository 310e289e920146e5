// Figures and the HTML report on hand-made result directories in the documented formats
// (docs/results-files.md): which figures are made, that the images are valid, and that the
// report is self-contained, complete and escaped.
#include "sacrwb/report/report.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "sacrwb/core/error.h"
#include "sacrwb/report/figures.h"

namespace sacrwb::report {
namespace {
namespace fs = std::filesystem;

using Names = std::vector<std::string>;

const Names kRunFigures = {"training_conflict", "training_reward", "attention_raw",
                           "attention_biased",  "attention_bias",  "sensitivity"};
const Names kCompareFigures = {"delay_vs_collisions", "ramp_awt", "ramp_aql"};

// A compare table.csv as `compare` writes it: two scenarios (layouts), full and mixed traffic.
std::string compare_table_csv() {
  return "layout,idm,rv_rate,demand,demand_vph,controller,seeds,episodes,crossed,collisions,"
         "collisions_controlled,collisions_human,cr_pct,cr_lo_pct,cr_hi_pct,awt_s,awt_ci95,"
         "delay_s,delay_ci95,delay_crossed_s,delay_crossed_ci95,delay_human_s,delay_human_ci95,"
         "delay_controlled_s,delay_controlled_ci95,aql_veh,aql_ci95,throughput_vph,"
         "throughput_ci95,service,min_movement_service,shield_rate\n"
         "dedicated,paper,1,medium,150,fcfs,2,2,400,5,5,0,1.25,0.5,2.9,7.5,0.4,9.1,0.5,8.2,0.4,"
         "0,0,9.1,0.5,0.8,0.05,1190,12,0.97,0.93,\n"
         "dedicated,paper,1,medium,150,aim,2,2,410,0,0,0,0,0,0.93,3.25,0.2,4.4,0.3,4.1,0.2,0,0,"
         "4.4,0.3,0.3,0.02,1201,11,0.99,0.98,\n"
         "dedicated,paper,0.5,medium,150,fcfs,2,2,380,6,4,2,1.58,0.7,3.4,8.5,0.6,11.2,0.9,9.9,"
         "0.7,12.5,1.1,10.1,0.8,0.9,0.06,1150,14,0.95,0.9,\n"
         "shared,paper,1,medium,150,fcfs,2,2,300,9,9,0,3,1.6,5.6,12.5,1.2,25.4,3.1,14.2,1.5,0,0,"
         "25.4,3.1,1.4,0.1,900,20,0.8,0.55,\n"
         "dedicated,paper,0.5,medium,150,signal,2,2,350,0,0,0,0,0,1.1,20.1,1.5,28.3,2.2,21.7,1.6,"
         "30.2,2.5,26.4,2.0,2.1,0.2,1050,15,0.88,0.7,\n";
}
const Names kAblationFigures = {"training_conflict",
                                "training_reward",
                                "ablation_reward_eff",
                                "ablation_vs_demand_awt",
                                "ablation_vs_demand_aql",
                                "ablation_vs_demand_cr",
                                "risk_loss",
                                "attention_raw",
                                "attention_biased",
                                "attention_bias",
                                "sensitivity"};
constexpr const char* kPngSignature = "\x89PNG\r\n\x1a\n";
constexpr const char* kInlinePng = "<img src=\"data:image/png;base64,";
// Attention history length of the fixtures (decision steps).
constexpr int kHistorySteps = 4;
constexpr int kEpisodes = 20;
// A run's metrics.csv before its first episode: a run, with no figures to make.
constexpr const char* kNoEpisodes = "episode,env_steps,wall_s\n";

void write(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

// A matrix with entry (i, j) = scale * (i - j), the shape of the analyze attention files.
std::string matrix(double scale) {
  std::string out;
  for (int i = 0; i < kHistorySteps; ++i) {
    for (int j = 0; j < kHistorySteps; ++j) out += (j ? "," : "") + std::to_string(scale * (i - j));
    out += "\n";
  }
  return out;
}

void write_attention(const fs::path& dir, bool with_bias) {
  write(dir / "attention_l0_h0_raw.csv", matrix(0.5));
  write(dir / "attention_l0_h0_biased.csv", matrix(0.3));
  if (with_bias) write(dir / "attention_l0_h0_bias.csv", matrix(-0.2));
  write(dir / "attention_l0_h0_weights.csv", matrix(0.1));
}

void write_sensitivity(const fs::path& path, double offset) {
  std::string s = "acc_mps2,risk\n";
  for (int a = -3; a <= 3; ++a)
    s += std::to_string(a) + "," + std::to_string(offset + 0.05 * (a + 3)) + "\n";
  write(path, s);
}

std::string metrics_csv() {
  std::string s =
      "episode,env_steps,wall_s,reward_total,reward_eff,reward_risk,reward_safe,conflict_rate,"
      "collision_rate_pct,awt_s,delay_s,aql_veh,critic_loss,actor_loss,alpha,risk_loss,risk_acc,"
      "steps_per_s,transitions,updates,crossed,collisions,entropy\n";
  for (int e = 1; e <= kEpisodes; ++e) {
    const std::string ep = std::to_string(e);
    // Losses are empty before the first update ("not applicable").
    const std::string loss = e < 3 ? "," : "0.5,-0.2";
    s += ep + "," + std::to_string(250 * e) + "," + std::to_string(0.5 * e) + "," +
         std::to_string(-1.0 + 0.1 * e) + "," + std::to_string(0.01 * e) + ",-0.4,0.01," +
         std::to_string(0.3 - 0.01 * e) + "," + std::to_string(10.0 - 0.4 * e) + ",1.5,2.0,0.1," +
         loss + ",0.12,0.6,0.7,500,276,10,80,3,\n";
  }
  return s;
}

std::string curves_csv(bool with_risk, double level) {
  std::string s =
      "episode,reward_eff,reward_eff_ci95,reward_total,reward_total_ci95,conflict_rate,"
      "conflict_rate_ci95,collision_rate_pct,collision_rate_pct_ci95,risk_loss,risk_loss_ci95,"
      "risk_acc,risk_acc_ci95\n";
  for (int e = 1; e <= kEpisodes; ++e) {
    const std::string v = std::to_string(level + 0.01 * e);
    s += std::to_string(e) + "," + v + ",0.02," + v + ",0.05,0.2,0.01,5,1," +
         (with_risk ? "0.6,0.05,0.7,0.02" : ",,,") + "\n";
  }
  return s;
}

std::string ramp_csv(double slope) {
  std::string s = "t_s,demand_vph,awt_s,aql_veh,queue_veh\n";
  for (int t = 0; t <= 100; t += 10)
    s += std::to_string(t) + "," + std::to_string(75 + 2.25 * t) + "," + std::to_string(slope * t) +
         "," + std::to_string(0.01 * slope * t) + ",0.5\n";
  return s;
}

class ReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("sacrwb-report-test-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    const fs::path run = root_ / "run";
    write(run / "config.toml",
          "# SAC-RWB variant\nvariant = \"full\"\nnote = \"a<b & c\"\n\n[train]\nepisodes = 20\n");
    write(run / "metrics.csv", metrics_csv());
    write_attention(run / "analysis", true);
    write_sensitivity(run / "analysis" / "sensitivity.csv", 0.4);

    const fs::path cmp = root_ / "compare";
    write(cmp / "config.toml", "[compare]\nseeds = 2\n");
    write(cmp / "table.csv", compare_table_csv());
    write(cmp / "ramp" / "fcfs.csv", ramp_csv(0.2));
    write(cmp / "ramp" / "aim.csv", ramp_csv(0.1));

    const fs::path abl = root_ / "ablation";
    write(abl / "config.toml", "[ablate]\nvariants = \"full,no-bias,no-risk\"\n");
    std::string table =
        "variant,demand,demand_vph,seeds,episodes,crossed,collisions,cr_pct,cr_lo_pct,cr_hi_pct,"
        "awt_s,awt_ci95,delay_s,delay_ci95,aql_veh,aql_ci95,throughput_vph,throughput_ci95\n";
    for (const char* v : {"full", "no-bias", "no-risk"})
      for (const char* d : {"low,75", "medium,150", "high,300"})
        table += std::string(v) + "," + d + ",2,2,300,2,0.67,0.2,2.4,4.75,0.3,6.1,0.4,0.2,0.03," +
                 "600,9\n";
    write(abl / "table.csv", table);
    write(abl / "curves" / "full.csv", curves_csv(true, 0.1));
    write(abl / "curves" / "no-bias.csv", curves_csv(true, 0.05));
    write(abl / "curves" / "no-risk.csv", curves_csv(false, 0.0));
    write_attention(abl / "analysis" / "full", true);
    write_attention(abl / "analysis" / "no-bias", true);
    write_sensitivity(abl / "analysis" / "full" / "sensitivity.csv", 0.3);
    write_sensitivity(abl / "analysis" / "no-bias" / "sensitivity.csv", 0.5);
    write(abl / "runs" / "full-s1" / "config.toml", "variant = \"full\"\n");
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }

  static void expect_valid_figures(const fs::path& dir, const Names& names) {
    for (const auto& name : names) {
      const std::string png = slurp(dir / "figures" / (name + ".png"));
      const std::string svg = slurp(dir / "figures" / (name + ".svg"));
      ASSERT_GT(png.size(), 8u) << name;
      EXPECT_EQ(png.compare(0, 8, kPngSignature), 0) << name << ".png is not a PNG";
      EXPECT_NE(svg.find("<svg"), std::string::npos) << name << ".svg is not an SVG";
      EXPECT_TRUE(fs::is_regular_file(dir / "figures" / (name + ".gp"))) << name;
    }
  }

  static fs::path root_;
};

fs::path ReportTest::root_;

TEST_F(ReportTest, KindsFollowTheFiles) {
  EXPECT_EQ(result_kind((root_ / "run").string()), ResultKind::kRun);
  EXPECT_EQ(result_kind((root_ / "compare").string()), ResultKind::kCompare);
  EXPECT_EQ(result_kind((root_ / "ablation").string()), ResultKind::kAblation);
  write(root_ / "other" / "notes.txt", "nothing here\n");
  try {
    result_kind((root_ / "other").string());
    FAIL() << "a directory of no known kind was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("other"), std::string::npos) << e.what();
  }
  EXPECT_THROW(result_kind((root_ / "missing").string()), ConfigError);
}

TEST_F(ReportTest, FiguresForEveryKindAreValidPngAndSvg) {
  const auto run = make_figures((root_ / "run").string());
  EXPECT_EQ(run, kRunFigures);
  expect_valid_figures(root_ / "run", kRunFigures);

  const auto cmp = make_figures((root_ / "compare").string());
  EXPECT_EQ(cmp, kCompareFigures);
  expect_valid_figures(root_ / "compare", kCompareFigures);
  // The headline: one panel per (demand, rv_rate), controllers by colour, layouts by shape.
  const std::string trade = slurp(root_ / "compare" / "figures" / "delay_vs_collisions.gp");
  EXPECT_NE(trade.find("set multiplot layout 1,2"), std::string::npos) << trade;
  EXPECT_NE(trade.find("'medium demand (150 veh/h), rv_rate 0.5'"), std::string::npos);
  EXPECT_NE(trade.find("title 'aim'"), std::string::npos);
  // signal appears only in the second panel; the first panel's key still names it.
  EXPECT_NE(trade.find("keyentry with points lc rgb '#009E73' pt 7 title 'signal'"),
            std::string::npos)
      << trade;
  EXPECT_NE(trade.find("'shared layout, paper IDM'"), std::string::npos);
  EXPECT_NE(trade.find("collision rate (%)"), std::string::npos);
  const std::string trade_data = slurp(root_ / "compare" / "figures" / "delay_vs_collisions.dat");
  EXPECT_NE(trade_data.find("\n3 25.4 1.6 5.6 22.3 28.5\n"), std::string::npos) << trade_data;

  const auto abl = make_figures((root_ / "ablation").string());
  EXPECT_EQ(abl, kAblationFigures);
  expect_valid_figures(root_ / "ablation", kAblationFigures);
  // The legends name the variants and the axes carry units.
  const std::string awt = slurp(root_ / "ablation" / "figures" / "ablation_vs_demand_awt.gp");
  EXPECT_NE(awt.find("'no-bias'"), std::string::npos);
  EXPECT_NE(awt.find("demand (veh/h)"), std::string::npos);
}

TEST_F(ReportTest, FiguresAreDeterministic) {
  const fs::path dir = root_ / "compare";
  make_figures(dir.string());
  const std::string png = slurp(dir / "figures" / "ramp_awt.png");
  const std::string svg = slurp(dir / "figures" / "ramp_awt.svg");
  make_figures(dir.string());
  EXPECT_EQ(png, slurp(dir / "figures" / "ramp_awt.png"));
  EXPECT_EQ(svg, slurp(dir / "figures" / "ramp_awt.svg"));
}

TEST_F(ReportTest, MissingInputsSkipExactlyTheirFigures) {
  // A run without the bias matrix and the sensitivity sweep (a no-risk run has neither).
  const fs::path run = root_ / "partial-run";
  write(run / "metrics.csv", metrics_csv());
  write_attention(run / "analysis", false);
  const Names expected = {"training_conflict", "training_reward", "attention_raw",
                          "attention_biased"};
  EXPECT_EQ(available_figures(run.string()), expected);
  EXPECT_EQ(make_figures(run.string()), expected);
  EXPECT_FALSE(fs::exists(run / "figures" / "attention_bias.png"));
  EXPECT_FALSE(fs::exists(run / "figures" / "sensitivity.png"));

  // An ablation without curves/no-bias.csv still has the risk-loss figure (from full).
  const fs::path abl = root_ / "ablation-table-only";
  write(abl / "table.csv", slurp(root_ / "ablation" / "table.csv"));
  const Names table_only = {"ablation_vs_demand_awt", "ablation_vs_demand_aql",
                            "ablation_vs_demand_cr"};
  EXPECT_EQ(available_figures(abl.string()), table_only);
  EXPECT_TRUE(available_figures((root_ / "other-empty").string()).empty());

  // A compare table alone makes the headline, unless it predates delay_crossed_s: its delay_s
  // then counted only the vehicles that left the box.
  const fs::path cmp = root_ / "compare-table-only";
  write(cmp / "table.csv", compare_table_csv());
  EXPECT_EQ(available_figures(cmp.string()), Names{"delay_vs_collisions"});
  const fs::path old = root_ / "compare-old-table";
  write(old / "table.csv",
        "layout,idm,demand,demand_vph,controller,seeds,episodes,crossed,collisions,cr_pct,"
        "cr_lo_pct,cr_hi_pct,awt_s,awt_ci95,delay_s,delay_ci95,aql_veh,aql_ci95,"
        "throughput_vph,throughput_ci95\n"
        "dedicated,paper,medium,150,fcfs,2,2,400,5,1.25,0.5,2.9,7.5,0.4,9.1,0.5,0.8,0.05,"
        "1190,12\n");
  EXPECT_TRUE(available_figures(old.string()).empty());

  // A run that has only begun: metrics.csv holds the header and no episode yet.
  const fs::path started = root_ / "started-run";
  write(started / "metrics.csv", metrics_csv().substr(0, metrics_csv().find('\n') + 1));
  EXPECT_TRUE(available_figures(started.string()).empty());
  EXPECT_TRUE(make_figures(started.string()).empty());
}

TEST_F(ReportTest, FiguresToAnotherFolderLeaveTheInputsAlone) {
  const fs::path run = root_ / "readonly-run";
  write(run / "metrics.csv", metrics_csv());
  const fs::path out = root_ / "elsewhere";
  EXPECT_EQ(make_figures(run.string(), out.string()),
            (Names{"training_conflict", "training_reward"}));
  EXPECT_TRUE(fs::is_regular_file(out / "training_reward.png"));
  EXPECT_FALSE(fs::exists(run / "figures"));
}

TEST_F(ReportTest, MalformedInputNamesTheFile) {
  const fs::path run = root_ / "bad-run";
  write(run / "metrics.csv", "episode,reward_total\n1,-1\n");  // no conflict_rate column
  try {
    make_figures(run.string());
    FAIL() << "a metrics.csv without conflict_rate was plotted";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("metrics.csv"), std::string::npos) << msg;
    EXPECT_NE(msg.find("conflict_rate"), std::string::npos) << msg;
  }
}

TEST_F(ReportTest, MissingGnuplotIsAClearError) {
  const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", (root_ / "no-such-bin").c_str(), 1);
  std::string msg;
  try {
    make_figures((root_ / "compare").string(), (root_ / "no-gnuplot").string());
  } catch (const Error& e) {
    msg = e.what();
  }
  ::setenv("PATH", path.c_str(), 1);
  EXPECT_NE(msg.find("gnuplot not found"), std::string::npos) << msg;
}

TEST_F(ReportTest, ReportIsSelfContainedCompleteAndEscaped) {
  ReportOptions opt;
  opt.dirs = {(root_ / "run").string(), (root_ / "compare").string(),
              (root_ / "ablation").string()};
  opt.title = "Fixture <report>";
  opt.out_path = (root_ / "report.html").string();
  opt.software_versions = "LibTorch: 9.8.7\ncompiler: Test <1>\nnot a version line\n";
  EXPECT_EQ(write_report(opt), opt.out_path);
  const std::string html = slurp(opt.out_path);

  EXPECT_EQ(count(html, kInlinePng),
            kRunFigures.size() + kCompareFigures.size() + kAblationFigures.size());
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("href=\"http"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);

  // Kinds, the run summary, both tables' values and the configs.
  for (const char* kind : {">run<", ">compare<", ">ablation<"})
    EXPECT_NE(html.find(kind), std::string::npos) << kind;
  EXPECT_NE(html.find(std::to_string(kEpisodes) + " episodes"), std::string::npos);
  EXPECT_NE(html.find("collision_rate_pct"), std::string::npos);
  for (const char* value : {"<td>fcfs</td>", "<td>aim</td>", "<td>1.25</td>", "<td>1190</td>",
                            "<td>3.25</td>", "<td>no-risk</td>", "<td>4.75</td>", "<td>0.67</td>"})
    EXPECT_NE(html.find(value), std::string::npos) << value;
  EXPECT_NE(html.find("runs/full-s1/config.toml"), std::string::npos);
  EXPECT_NE(html.find("<details>"), std::string::npos);
  EXPECT_NE(html.find("a&lt;b &amp; c"), std::string::npos);
  EXPECT_EQ(html.find("a<b"), std::string::npos);
  EXPECT_NE(html.find("<title>Fixture &lt;report&gt;</title>"), std::string::npos);
  // Software versions: sacrwb's, the given lines, gnuplot's.
  EXPECT_NE(html.find("<tr><th>sacrwb</th>"), std::string::npos);
  const auto torch = html.find("<tr><th>LibTorch</th><td>9.8.7</td></tr>");
  const auto compiler = html.find("<tr><th>compiler</th><td>Test &lt;1&gt;</td></tr>");
  const auto gnuplot = html.find("<tr><th>gnuplot</th><td>gnuplot ");
  ASSERT_NE(torch, std::string::npos);
  ASSERT_NE(compiler, std::string::npos);
  ASSERT_NE(gnuplot, std::string::npos);
  EXPECT_LT(torch, compiler);
  EXPECT_LT(compiler, gnuplot);
  EXPECT_EQ(html.find("not a version line"), std::string::npos);
}

TEST_F(ReportTest, EvalJsonIsATableInFileOrderWithTheNumbersAsWritten) {
  const fs::path run = root_ / "evaluated-run";
  write(run / "metrics.csv", kNoEpisodes);
  // Two lines as `sacrwb eval --format json` writes them; the keys are out of alphabetical
  // order, and 1e300 would print as 1e+300 after a round trip through a double.
  write(run / "eval.json",
        "{\"controller\":\"sac:runs/a\\\"b\",\"demand\":\"medium\","
        "\"awt_s\":0.026259999999995617,\"crossed\":325,\"huge\":1e300,\"ok\":true,"
        "\"none\":null}\n"
        "\n"
        "{\"controller\":\"fcfs\",\"awt_s\":-3}\n");
  ReportOptions opt;
  opt.dirs = {run.string()};
  opt.save_figures = false;
  const std::string html = render_report(opt);
  std::size_t at = 0;
  for (const char* row :
       {"<table>\n<tbody>\n<tr><th>controller</th><td>sac:runs/a&quot;b</td></tr>\n",
        "<tr><th>demand</th><td>medium</td></tr>\n",
        "<tr><th>awt_s</th><td title=\"0.026259999999995617\">0.02626</td></tr>\n",
        "<tr><th>crossed</th><td>325</td></tr>\n", "<tr><th>huge</th><td>1e300</td></tr>\n",
        "<tr><th>ok</th><td>true</td></tr>\n", "<tr><th>none</th><td>null</td></tr>\n",
        "</tbody></table>\n<table>\n<tbody>\n<tr><th>controller</th><td>fcfs</td></tr>\n",
        "<tr><th>awt_s</th><td>-3</td></tr>\n</tbody></table>\n"}) {
    const auto found = html.find(row, at);
    ASSERT_NE(found, std::string::npos) << row;
    EXPECT_EQ(found, at == 0 ? found : at) << row;  // each row right after the one before
    at = found + std::string(row).size();
  }
  EXPECT_EQ(html.find("<pre>"), std::string::npos);
}

TEST_F(ReportTest, EvalJsonThatIsNotFlatIsShownAsItIs) {
  for (const std::string& text :
       {std::string("{\"a\":{\"b\":1}}\n"), std::string("{\"a\":[1]}\n"), std::string("[1,2]\n"),
        std::string("{\"a\":1} trailing\n"), std::string("{\"a\":\n")}) {
    const fs::path run = root_ / "nested-eval-run";
    write(run / "metrics.csv", kNoEpisodes);
    write(run / "eval.json", text);
    ReportOptions opt;
    opt.dirs = {run.string()};
    opt.save_figures = false;
    const std::string html = render_report(opt);
    EXPECT_NE(html.find("<h3>Evaluation (eval.json)</h3>\n<pre>" + html_escape(text) + "</pre>"),
              std::string::npos)
        << text;
    EXPECT_EQ(html.find("<tr><th>a</th>"), std::string::npos) << text;
  }
}

TEST_F(ReportTest, ReportWithoutSavingLeavesTheDirectoryAlone) {
  const fs::path run = root_ / "untouched-run";
  write(run / "metrics.csv", metrics_csv());
  ReportOptions opt;
  opt.dirs = {run.string()};
  opt.save_figures = false;
  const std::string html = render_report(opt);
  EXPECT_EQ(count(html, kInlinePng), 2u);
  EXPECT_FALSE(fs::exists(run / "figures"));
}

TEST_F(ReportTest, ReportRejectsADirectoryOfNoKnownKind) {
  write(root_ / "not-results" / "readme.txt", "x\n");
  ReportOptions opt;
  opt.dirs = {(root_ / "run").string(), (root_ / "not-results").string()};
  opt.out_path = (root_ / "bad.html").string();
  EXPECT_THROW(write_report(opt), ConfigError);
  EXPECT_FALSE(fs::exists(root_ / "bad.html"));
}

TEST(HtmlTest, EscapeAndBase64) {
  EXPECT_EQ(html_escape("a<b & \"c\" 'd'>"), "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;");
  // RFC 4648 section 10 test vectors.
  EXPECT_EQ(base64_encode(""), "");
  EXPECT_EQ(base64_encode("f"), "Zg==");
  EXPECT_EQ(base64_encode("fo"), "Zm8=");
  EXPECT_EQ(base64_encode("foo"), "Zm9v");
  EXPECT_EQ(base64_encode("foobar"), "Zm9vYmFy");
}

}  // namespace
}  // namespace sacrwb::report
