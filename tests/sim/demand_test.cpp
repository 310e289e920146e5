#include "sacrwb/sim/demand.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "sacrwb/core/error.h"

namespace sacrwb::sim {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

std::array<int, kNumMovements> count_arrivals(const DemandProfile& p, double horizon) {
  DemandGenerator g(&p, 9);
  std::vector<DemandGenerator::Arrival> out;
  g.generate(horizon, out);
  std::array<int, kNumMovements> n{};
  double last = 0;
  for (const auto& a : out) {
    EXPECT_GE(a.time_s, last);
    last = a.time_s;
    ++n[a.movement];
  }
  return n;
}

TEST(Demand, PresetRatesArePoisson) {
  DemandConfig cfg;
  cfg.profile = "medium";
  const DemandProfile p = DemandProfile::from_config(cfg);
  const double horizon = 100000.0;
  const auto n = count_arrivals(p, horizon);
  for (int m = 0; m < kNumControlledMovements; ++m) {
    const double expected = 150.0 * horizon / 3600.0;  // 4167
    EXPECT_NEAR(n[m], expected, 4 * std::sqrt(expected)) << m;
  }
  for (int m = kNumControlledMovements; m < kNumMovements; ++m) EXPECT_EQ(n[m], 0);
  EXPECT_NEAR(p.mean_total_vph(1000), 1200.0, 1e-9);
}

// Another future from a point in time: what was drawn up to it stays, what follows is a new
// draw of the same process (same rates), the same for the same seed.
TEST(Demand, ResampleAfterKeepsThePastAndRedrawsTheFutureAtTheSameRates) {
  DemandConfig cfg;
  cfg.profile = "medium";
  const DemandProfile p = DemandProfile::from_config(cfg);
  DemandGenerator original(&p, 9);
  std::vector<DemandGenerator::Arrival> past, future;
  original.generate(600.0, past);
  ASSERT_FALSE(past.empty());
  DemandGenerator other = original, again = original;
  original.generate(4000.0, future);
  other.resample_after(600.0, 31);
  again.resample_after(600.0, 31);
  std::vector<DemandGenerator::Arrival> a, b;
  other.generate(4000.0, a);
  again.generate(4000.0, b);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].time_s, b[i].time_s);
    EXPECT_GT(a[i].time_s, 600.0);
  }
  ASSERT_FALSE(a.empty());
  EXPECT_NE(a.front().time_s, future.front().time_s);
  // Rates: 8 controlled movements at 150 veh/h over a long horizon after the resample.
  DemandGenerator longer = original;
  longer.resample_after(4000.0, 5);
  std::vector<DemandGenerator::Arrival> many;
  const double horizon = 50000.0;
  longer.generate(4000.0 + horizon, many);
  const double expected = 8 * 150.0 * horizon / 3600.0;
  EXPECT_NEAR(static_cast<double>(many.size()), expected, 4 * std::sqrt(expected));
}

TEST(Demand, RampRisesFromLowToHigh) {
  DemandConfig cfg;
  cfg.profile = "ramp";
  cfg.ramp_duration_s = 1000;
  const DemandProfile p = DemandProfile::from_config(cfg);
  EXPECT_DOUBLE_EQ(p.rate_vph(0, 0.0), 75.0);
  EXPECT_DOUBLE_EQ(p.rate_vph(0, 500.0), 187.5);
  EXPECT_DOUBLE_EQ(p.rate_vph(0, 2000.0), 300.0);
  // Thinning keeps the expected count: integral of the ramp over 1000 s = 52.1 per movement.
  int total = 0;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    DemandGenerator g(&p, seed);
    std::vector<DemandGenerator::Arrival> out;
    g.generate(1000.0, out);
    total += static_cast<int>(out.size());
  }
  const double expected = 40 * 8 * 187.5 * 1000 / 3600.0;
  EXPECT_NEAR(total, expected, 4 * std::sqrt(expected));
}

TEST(Demand, CsvProfile) {
  DemandConfig cfg;
  cfg.profile = write_temp("flows.csv", "time_s,S_GS,W-GL\n0,100,0\n500,0,200\n");
  const DemandProfile p = DemandProfile::from_config(cfg);
  const MovementId sgs = parse_movement("S-GS"), wgl = parse_movement("W-GL");
  EXPECT_DOUBLE_EQ(p.rate_vph(sgs, 10), 100);
  EXPECT_DOUBLE_EQ(p.rate_vph(sgs, 600), 0);
  EXPECT_DOUBLE_EQ(p.rate_vph(wgl, 600), 200);
  EXPECT_DOUBLE_EQ(p.rate_vph(parse_movement("N-GS"), 10), 0);
}

TEST(Demand, CsvErrorsNameFileAndLine) {
  DemandConfig cfg;
  auto err = [&](const std::string& text) {
    cfg.profile = write_temp("bad.csv", text);
    try {
      DemandProfile::from_config(cfg);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err("time_s,S_GS\n0,abc\n").find("bad.csv:2"), std::string::npos);
  EXPECT_NE(err("time_s,Q_GS\n0,1\n").find("Q_GS"), std::string::npos);
  EXPECT_NE(err("time_s,S_GS\n0,1\n0,2\n").find("increase"), std::string::npos);
  EXPECT_NE(err("S_GS\n1\n").find("time_s"), std::string::npos);
  EXPECT_NE(err("time_s,S_GS\n0,1,2\n").find("columns"), std::string::npos);
  cfg.profile = "no/such/file.csv";
  EXPECT_THROW(DemandProfile::from_config(cfg), Error);
}

// A row of zero flow then one that starts late: the first arrival comes after it, drawn at
// once (thinning at the maximum rate would reject about 10^9 candidates first).
TEST(Demand, LongZeroFlowRowsCostOneDraw) {
  DemandConfig cfg;
  cfg.profile = write_temp("late.csv", "time_s,N_GS\n0,0\n1e9,3600\n");
  const DemandProfile p = DemandProfile::from_config(cfg);
  DemandGenerator g(&p, 3);
  std::vector<DemandGenerator::Arrival> out;
  g.generate(1e9 - 1, out);
  EXPECT_TRUE(out.empty());
  g.generate(1e9 + 3600, out);
  ASSERT_GT(out.size(), 3000u);  // 3600 veh/h for an hour
  EXPECT_LT(out.size(), 4200u);
  EXPECT_GE(out.front().time_s, 1e9);
}

// strtod reads nan, inf and overflowing numbers; none is a flow or a time. Each is a
// ConfigError (the CLI's exit 2) naming the file, line and column.
TEST(Demand, CsvRejectsNonFiniteNumbers) {
  DemandConfig cfg;
  for (const char* text :
       {"time_s,N_GS\n0,nan\n", "time_s,N_GS\n0,-nan\n", "time_s,N_GS\n0,inf\n",
        "time_s,N_GS\n0,1e999\n", "time_s,N_GS\n0,10\ninf,20\n", "time_s,N_GS\n0,10\nnan,20\n",
        "time_s,N_GS\n0,10\n-5,20\n", "time_s,N_GS\n0,10\n1e400,20\n"}) {
    cfg.profile = write_temp("nonfinite.csv", text);
    try {
      DemandProfile::from_config(cfg);
      ADD_FAILURE() << "accepted " << text;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("nonfinite.csv:"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace sacrwb::sim
