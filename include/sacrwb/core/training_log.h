// A training run's metrics.csv: one EpisodeRecord per episode. The columns, their order and
// their CSV form are defined here once; the trainers write records and the readers (ablate,
// report, figures) read them, so a column cannot drift between the writer and its readers.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace sacrwb {

class CsvWriter;

struct EpisodeRecord {
  // An empty cell: not measured in this episode or by this algorithm (no update yet, no
  // risk predictor, the DQN has no entropy).
  using Maybe = std::optional<double>;

  std::int64_t episode = 0;    // 1-based
  std::int64_t env_steps = 0;  // decision steps since the run began
  double wall_s = 0;           // training wall time since the run began, s
  // Reward per transition: total and its efficiency, risk and safety parts.
  Maybe reward_total, reward_eff, reward_risk, reward_safe;
  double conflict_rate = 0;  // agent outcomes ending in a collision / agent outcomes
  // The episode's world metrics (sim::Metrics).
  double collision_rate_pct = 0, awt_s = 0, delay_s = 0, aql_veh = 0;
  // Per-update means (critic_loss is the TD loss and alpha the exploration rate for the DQN),
  // the risk predictor's loss per batch and its held-out accuracy.
  Maybe critic_loss, actor_loss, alpha, risk_loss, risk_acc;
  double steps_per_s = 0;  // decision steps per second of the episode (all ranks)
  std::int64_t transitions = 0, updates = 0, crossed = 0, collisions = 0;
  Maybe entropy;      // policy entropy per update
  Maybe shield_rate;  // shielded decisions / decisions
  // Passes through a shared conflict zone with post-encroachment time below 1.5 s
  // (sim::Metrics::pet_events): what the red team is trained to raise.
  std::int64_t near_misses = 0;
  // The learned ordering policy's DAgger episodes: the share of decisions with two or more
  // candidates where the policy driving picked one the rollouts score the least.
  Maybe agreement;

  // Every column in file order as v(name, member). Adding a column is a member above and a
  // line here: the header, the writer and the readers follow.
  template <class Self, class V>
  static void columns(Self& r, V&& v) {
    v("episode", r.episode);
    v("env_steps", r.env_steps);
    v("wall_s", r.wall_s);
    v("reward_total", r.reward_total);
    v("reward_eff", r.reward_eff);
    v("reward_risk", r.reward_risk);
    v("reward_safe", r.reward_safe);
    v("conflict_rate", r.conflict_rate);
    v("collision_rate_pct", r.collision_rate_pct);
    v("awt_s", r.awt_s);
    v("delay_s", r.delay_s);
    v("aql_veh", r.aql_veh);
    v("critic_loss", r.critic_loss);
    v("actor_loss", r.actor_loss);
    v("alpha", r.alpha);
    v("risk_loss", r.risk_loss);
    v("risk_acc", r.risk_acc);
    v("steps_per_s", r.steps_per_s);
    v("transitions", r.transitions);
    v("updates", r.updates);
    v("crossed", r.crossed);
    v("collisions", r.collisions);
    v("entropy", r.entropy);
    v("shield_rate", r.shield_rate);
    v("near_misses", r.near_misses);
    v("agreement", r.agreement);
  }

  // The value of a column by name (nullopt for an empty cell); throws Error for a name that is
  // not a column.
  Maybe value(const std::string& column) const;
};

// The column names in file order.
const std::vector<std::string>& training_log_columns();

// Appends records to a run's metrics.csv, writing the header when the file is new.
class TrainingLogWriter {
 public:
  explicit TrainingLogWriter(const std::string& path);
  ~TrainingLogWriter();
  void write(const EpisodeRecord& r);  // one row, flushed

 private:
  std::unique_ptr<CsvWriter> csv_;
};

// A metrics.csv as read back.
struct TrainingLog {
  std::string path;
  std::vector<std::string> columns;  // the record's columns the file holds, in record order
  std::vector<EpisodeRecord> episodes;
  bool has(const std::string& column) const;
};

// Reads a metrics.csv. Columns the file lacks (a run of an older version) read as empty or 0
// (TrainingLog::has tells which); unknown columns are ignored. A missing file, a ragged row or
// a cell that is not a number throws Error naming the file and line.
TrainingLog read_training_log(const std::string& path);

// Keeps the header and the rows of the first `episodes` episodes (a resumed run rewrites the
// later rows, which a crash or stop may have left behind). Atomic: temp file, then rename.
void truncate_training_log(const std::string& path, std::int64_t episodes);

}  // namespace sacrwb
