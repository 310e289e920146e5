#include "sacrwb/core/training_log.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "sacrwb/core/csv.h"
#include "sacrwb/core/error.h"

namespace sacrwb {
namespace {

namespace fs = std::filesystem;

fs::path temp_file(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("sacrwb_log_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::remove(dir / name);
  return dir / name;
}

EpisodeRecord sample(std::int64_t episode) {
  EpisodeRecord r;
  r.episode = episode;
  r.env_steps = 250 * episode;
  r.wall_s = 1.5 * static_cast<double>(episode);
  r.reward_total = -0.25;
  r.reward_eff = 0.125;
  r.conflict_rate = 0.5;
  r.collision_rate_pct = 2.0;
  r.awt_s = 3.0;
  r.alpha = 0.12;
  r.risk_acc = 0.75;
  r.transitions = 40;
  r.updates = 10;
  r.crossed = 30;
  r.collisions = 1;
  return r;  // critic_loss, actor_loss, risk_loss, entropy, shield_rate ... left empty
}

TEST(TrainingLog, HeaderIsTheRecordsColumnsAndRowsRoundTrip) {
  const fs::path p = temp_file("metrics.csv");
  {
    TrainingLogWriter w(p.string());
    w.write(sample(1));
    w.write(sample(2));
  }
  const CsvTable t = read_csv(p.string());
  EXPECT_EQ(t.header, training_log_columns());
  EXPECT_EQ(t.header.front(), "episode");
  EXPECT_EQ(t.rows[0][t.column("critic_loss")], "");  // empty cell, not 0
  EXPECT_EQ(t.rows[1][t.column("env_steps")], "500");

  const TrainingLog log = read_training_log(p.string());
  ASSERT_EQ(log.episodes.size(), 2u);
  EXPECT_EQ(log.columns, training_log_columns());
  const EpisodeRecord& r = log.episodes[1];
  EXPECT_EQ(r.episode, 2);
  EXPECT_EQ(r.env_steps, 500);
  EXPECT_DOUBLE_EQ(r.wall_s, 3.0);
  EXPECT_DOUBLE_EQ(*r.reward_eff, 0.125);
  EXPECT_FALSE(r.critic_loss.has_value());
  EXPECT_FALSE(r.shield_rate.has_value());
  EXPECT_EQ(r.collisions, 1);
  EXPECT_DOUBLE_EQ(*r.value("risk_acc"), 0.75);
  EXPECT_DOUBLE_EQ(*r.value("crossed"), 30.0);
  EXPECT_FALSE(r.value("entropy").has_value());
  EXPECT_THROW(r.value("no_such_column"), Error);
}

TEST(TrainingLog, AppendsToAnExistingFileWithoutASecondHeader) {
  const fs::path p = temp_file("append.csv");
  TrainingLogWriter(p.string()).write(sample(1));
  TrainingLogWriter(p.string()).write(sample(2));
  EXPECT_EQ(read_training_log(p.string()).episodes.size(), 2u);
  truncate_training_log(p.string(), 1);
  const TrainingLog log = read_training_log(p.string());
  ASSERT_EQ(log.episodes.size(), 1u);
  EXPECT_EQ(log.episodes[0].episode, 1);
}

TEST(TrainingLog, OlderFilesReadWithTheirColumnsAndBadCellsNameTheLine) {
  const fs::path p = temp_file("old.csv");
  std::ofstream(p) << "episode,reward_total,conflict_rate\n1,-1,0.5\n2,,0.25\n";
  const TrainingLog log = read_training_log(p.string());
  EXPECT_TRUE(log.has("conflict_rate"));
  EXPECT_FALSE(log.has("shield_rate"));
  ASSERT_EQ(log.episodes.size(), 2u);
  EXPECT_FALSE(log.episodes[1].reward_total.has_value());
  EXPECT_DOUBLE_EQ(log.episodes[1].conflict_rate, 0.25);

  std::ofstream(p) << "episode,conflict_rate\n1,0.5\n2,lots\n";
  try {
    read_training_log(p.string());
    FAIL() << "a cell that is not a number was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(":3:"), std::string::npos) << e.what();
  }
}

// A kill can stop a row half-written; resuming from the checkpoint of episode 2 keeps rows 1
// and 2 whole and nothing of the rest, even when a cut row starts with a small number.
TEST(TrainingLog, TruncateKeepsWholeRowsUpToTheCheckpoint) {
  const fs::path path = temp_file("cut.csv");
  std::ofstream(path) << "episode,env_steps,wall_s\n1,60,0.5\n2,120,1.0\n3,180,1.5\n1";
  truncate_training_log(path.string(), 2);
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "episode,env_steps,wall_s\n1,60,0.5\n2,120,1.0\n");
  std::ofstream(path, std::ios::trunc) << "episode,env_steps,wall_s\n1,60,0.5\n2,12";
  truncate_training_log(path.string(), 2);
  EXPECT_EQ(read_csv(path.string()).rows.size(), 1u);
}

// A file that starts with a byte-order mark on a line of its own reads (read_csv skips the mark
// and the blank line); the trim reads past it the same way, so the trimmed file still reads.
// fuzz_run_dir found the header taken for the mark's line.
TEST(TrainingLog, TruncateReadsPastAByteOrderMarkAsTheReaderDoes) {
  const fs::path path = temp_file("bom.csv");
  std::ofstream(path, std::ios::binary) << "\xEF\xBB\xBF\nepisode,env_steps\n1,60\n2,120\n3,180\n";
  ASSERT_EQ(read_csv(path.string()).rows.size(), 3u);
  truncate_training_log(path.string(), 2);
  const CsvTable t = read_csv(path.string());
  EXPECT_EQ(t.header.front(), "episode");
  EXPECT_EQ(t.rows.size(), 2u);
}

}  // namespace
}  // namespace sacrwb
