#include "sacrwb/experiment/ablate.h"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>

#include "sacrwb/core/csv.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/files.h"
#include "sacrwb/core/progress_meter.h"
#include "sacrwb/core/subprocess.h"
#include "sacrwb/core/training_log.h"
#include "sacrwb/core/version.h"
#include "sacrwb/experiment/analyze.h"
#include "sacrwb/experiment/compare.h"
#include "sacrwb/experiment/evaluate.h"
#include "sacrwb/experiment/run_files.h"
#include "sacrwb/experiment/train_config.h"
#include "tables.h"

namespace sacrwb::experiment {
namespace fs = std::filesystem;

namespace {

struct AblationFile {
  AblationConfig ablation;
  void visit(config::Visitor& v) {
    v.section("ablation", ablation, "Variants, seeds and protocol of `sacrwb ablate`.");
  }
};

struct Run {
  std::string variant;  // the label of the first variant trained this way
  std::int64_t seed;
  fs::path dir;
  std::vector<std::string> overrides;  // of the training, variant=... included
};

// A table row: LABEL=BASE+key=value...@key=value... ("full" alone: label and base full).
// '+' overrides change the training, '@' overrides only the evaluation, so variants that
// differ in '@' parts share their trained runs (a test-time shield on the same policy).
struct VariantSpec {
  std::string label, base;
  std::vector<std::string> train, eval;
  std::string training_key() const {
    std::string k = base;
    for (const auto& t : train) k += "+" + t;
    return k;
  }
};

VariantSpec parse_variant(const std::string& spec) {
  VariantSpec v;
  const auto eq = spec.find('=');
  const auto plus_or_at = spec.find_first_of("+@");
  std::string rest = spec;
  if (eq != std::string::npos && eq < plus_or_at) {
    v.label = spec.substr(0, eq);
    rest = spec.substr(eq + 1);
  }
  std::size_t b = 0;
  char kind = 0;
  while (b <= rest.size()) {
    const std::size_t e = std::min(rest.find_first_of("+@", b), rest.size());
    const std::string part = rest.substr(b, e - b);
    if (kind == 0)
      v.base = part;
    else
      (kind == '+' ? v.train : v.eval).push_back(part);
    if (e == rest.size()) break;
    kind = rest[e];
    b = e + 1;
  }
  if (v.label.empty()) v.label = v.base;
  return v;
}

std::vector<VariantSpec> variant_specs(const std::vector<std::string>& variants) {
  std::vector<VariantSpec> out;
  for (const auto& s : variants) out.push_back(parse_variant(s));
  return out;
}

// Episodes the run's metrics.csv holds (0 when absent).
std::int64_t episodes_logged(const fs::path& dir) {
  if (!fs::exists(dir / kMetricsFile)) return 0;
  return static_cast<std::int64_t>(
      read_training_log((dir / kMetricsFile).string()).episodes.size());
}

// Starts `exe args...` with stdout and stderr appended to `log`; returns the child's pid.
pid_t spawn(const std::string& exe, const std::vector<std::string>& args, const fs::path& log) {
  subprocess::Command c;
  c.program = exe;
  c.args = args;
  c.out = subprocess::Redirect::append(log.string());
  c.err = subprocess::Redirect::to_stdout();
  return subprocess::spawn(c);
}

// One report per (variant, demand) from the runs' reports: means across training seeds with
// Student-t intervals, pooled counts with the Wilson interval.
EvalReport combine(const std::vector<const EvalReport*>& reports) {
  EvalReport out = *reports.front();
  out.seeds = static_cast<std::int64_t>(reports.size());
  out.collisions = out.crossed = 0;
  for (const auto* r : reports) {
    out.collisions += r->collisions;
    out.crossed += r->crossed;
  }
  out.episodes = reports.front()->seeds * reports.front()->episodes;
  for (auto& m : out.metrics) {
    std::vector<double> xs;
    for (const auto* r : reports) xs.push_back(r->metric(m.key).mean);
    std::tie(m.mean, m.ci95) = mean_ci95(xs);
  }
  const auto [lo, hi] = wilson95(out.collisions, out.crossed);
  out.cr_wilson_lo_pct = 100.0 * lo;
  out.cr_wilson_hi_pct = 100.0 * hi;
  return out;
}

// Where a key given to `ablate --set` outside [ablation] belongs.
std::string training_key_hint(const std::string& key) {
  if (key.rfind("ablation.", 0) == 0) return "";
  return "a training key goes in ablation.train_overrides (every run, e.g. --set "
         "ablation.train_overrides=" +
         key + "=VALUE) or in a variant: LABEL=BASE+" + key + "=VALUE (its training) or @" + key +
         "=VALUE (its evaluation only)";
}

// How `text` (an existing config.toml) differs from the configuration `ours`, key by key, so
// that a file whose comments changed still resumes.
std::string ablation_config_differences(const std::string& text, const config::Visit& ours) {
  AblationFile f;
  return config_text_differences(text, config::visitor_of(f), ours);
}

std::string curves_csv(const std::vector<Run>& runs) {
  static const char* kColumns[] = {"reward_eff",         "reward_total", "conflict_rate",
                                   "collision_rate_pct", "risk_loss",    "risk_acc"};
  std::vector<TrainingLog> logs;
  std::size_t episodes = SIZE_MAX;
  for (const auto& r : runs) {
    logs.push_back(read_training_log((r.dir / kMetricsFile).string()));
    episodes = std::min(episodes, logs.back().episodes.size());
  }
  CsvText csv;
  std::vector<std::string> header = {"episode"};
  for (const char* c : kColumns) {
    header.push_back(c);
    header.push_back(std::string(c) + "_ci95");
  }
  csv.header(header);
  for (std::size_t e = 0; e < episodes; ++e) {
    csv << static_cast<long long>(e + 1);
    for (const char* c : kColumns) {
      std::vector<double> xs;
      for (const auto& log : logs)
        if (log.has(c))
          if (const auto x = log.episodes[e].value(c)) xs.push_back(*x);
      if (xs.empty()) {
        csv << ""
            << "";
      } else {
        const auto [m, ci] = mean_ci95(xs);
        csv << m << ci;
      }
    }
    csv.end_row();
  }
  return csv.str();
}

}  // namespace

std::string ablation_keys_toml(const std::string& path) {
  AblationFile file;
  const auto visit = config::visitor_of(file);
  if (!path.empty()) config::load_toml_file(path, visit);
  return config::to_toml(visit);
}

void AblationConfig::visit(config::Visitor& v) {
  v.text("train_config", train_config,
         "Training config every run starts from (relative to the working directory).");
  v.text("train_overrides", train_overrides,
         "Overrides for every run, comma-separated section.key=value (e.g. train.episodes=120).");
  v.text("variants", variants,
         "Variants to train, comma-separated: full, no-bias, no-risk, or LABEL=BASE+key=value"
         "@key=value (a base variant with training '+' and evaluation-only '@' overrides).");
  v.text("seeds", seeds, "Training seeds, comma-separated.");
  v.text("demands", demands, "Evaluation demands, comma-separated presets or CSV files.");
  v.text("table_demand", table_demand, "The demand of the Table III analogue (one of demands).");
  v.integer("eval_seeds", eval_seeds, 1, 30, "Evaluation seeds per run.");
  v.integer("eval_first_seed", eval_first_seed, 0, 1 << 30, "First evaluation seed.");
  v.integer("eval_episodes", eval_episodes, 1, 10000, "Evaluation episodes per seed.");
  v.integer("eval_steps", eval_steps, 1, 1000000, "Decision steps per evaluation episode.");
  v.integer("min_crossed", min_crossed, 0, 100000000,
            "Evaluation episodes are added until this many vehicles crossed per run and demand.");
  v.flag("analyze", analyze,
         "Attention maps and action sensitivity of the first seed's run of each variant with a "
         "predictor, and `analyze risk-eval` of every seed's run (risk_eval.csv).");
}

AblationConfig::Lists AblationConfig::lists() const {
  const Lists l{split_list(variants), split_list(seeds), split_list(demands),
                split_list(train_overrides)};
  if (l.variants.empty())
    throw ConfigError("", "ablation.variants", "at least one variant is needed");
  std::vector<std::string> labels;
  for (const auto& v : variant_specs(l.variants)) {
    if (v.base != "full" && v.base != "no-bias" && v.base != "no-risk")
      throw ConfigError("", "ablation.variants",
                        "'" + v.base +
                            "'; allowed: full, no-bias, no-risk (optionally as "
                            "LABEL=BASE+key=value@key=value)");
    if (v.label.find_first_of("/ ") != std::string::npos || v.label.empty())
      throw ConfigError("", "ablation.variants", "label '" + v.label + "' is not a plain name");
    if (std::find(labels.begin(), labels.end(), v.label) != labels.end())
      throw ConfigError("", "ablation.variants", "label '" + v.label + "' appears twice");
    labels.push_back(v.label);
  }
  if (l.seeds.empty()) throw ConfigError("", "ablation.seeds", "at least one seed");
  for (const auto& s : l.seeds)
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos)
      throw ConfigError("", "ablation.seeds", "'" + s + "' is not a non-negative integer");
  check_unique(l.seeds, "ablation.seeds");
  const auto& d = l.demands;
  if (d.empty()) throw ConfigError("", "ablation.demands", "at least one demand");
  check_unique(d, "ablation.demands");
  if (std::find(d.begin(), d.end(), table_demand) == d.end())
    throw ConfigError("", "ablation.table_demand", "'" + table_demand + "' is not in demands");
  if (!fs::exists(train_config))
    throw ConfigError("", "ablation.train_config", train_config + ": no such file");
  return l;
}

namespace {

// Fails on a bad override before anything is started.
void check_overrides(const AblationConfig& c, const AblationConfig::Lists& lists,
                     const std::vector<VariantSpec>& specs) {
  for (const auto& v : specs) {
    auto ov = lists.train_overrides;
    ov.push_back("variant=" + v.base);
    ov.insert(ov.end(), v.train.begin(), v.train.end());
    (void)load_train_config(c.train_config, ov);
    ov.insert(ov.end(), v.eval.begin(), v.eval.end());
    (void)load_train_config(c.train_config, ov);
  }
}

// The trainings of an ablation: one run per distinct training and seed, named after the first
// variant trained that way.
struct Plan {
  std::vector<Run> runs;
  std::map<std::string, std::string> trained_as;  // training key -> label of its runs
  std::int64_t episodes = 0;                      // of a finished run
  std::vector<std::string> train_overrides;       // every run's (ablation.train_overrides)

  std::vector<std::size_t> runs_of(const VariantSpec& v) const {
    std::vector<std::size_t> idx;
    for (std::size_t k = 0; k < runs.size(); ++k)
      if (runs[k].variant == trained_as.at(v.training_key())) idx.push_back(k);
    return idx;
  }
};

Plan plan_runs(const AblationConfig& c, const AblationConfig::Lists& lists,
               const std::vector<VariantSpec>& specs, const fs::path& out) {
  Plan plan;
  for (const auto& v : specs) {
    if (!plan.trained_as.emplace(v.training_key(), v.label).second) continue;
    std::vector<std::string> ov = {"variant=" + v.base};
    ov.insert(ov.end(), v.train.begin(), v.train.end());
    for (const auto& s : lists.seeds)
      plan.runs.push_back({v.label, std::stoll(s), out / "runs" / (v.label + "-s" + s), ov});
  }
  plan.train_overrides = lists.train_overrides;
  plan.episodes = load_train_config(c.train_config, plan.train_overrides).train.episodes;
  return plan;
}

// A finished run without its checkpoint (the committed runs ship without weights) can be
// neither evaluated nor resumed, and retraining it would delete what someone keeps: refuse
// before anything starts.
void refuse_runs_without_weights(const AblateOptions& o, const Plan& plan) {
  for (const auto& r : plan.runs)
    if (!o.overwrite && !fs::exists(r.dir / kCheckpointFile) &&
        episodes_logged(r.dir) >= plan.episodes)
      throw InputError(r.dir.string() +
                       ": a finished run without its checkpoint.pt (committed "
                       "runs ship without their weights): ablate can neither evaluate it nor "
                       "train it again without deleting it; give another --out (its table and "
                       "figures stay readable by sacrwb report)");
}

using Training = std::pair<const Run*, std::vector<std::string>>;

// The `sacrwb train` command line of every run still to train: finished runs are reused,
// interrupted ones resumed from their checkpoint.
std::vector<Training> pending_trainings(const AblateOptions& o, const AblationConfig& c,
                                        const Plan& plan, AblationSummary& summary) {
  std::vector<Training> pending;
  for (const auto& r : plan.runs) {
    const bool has_ckpt = fs::exists(r.dir / kCheckpointFile);
    if (has_ckpt && episodes_logged(r.dir) >= plan.episodes) {
      ++summary.runs_reused;
      continue;
    }
    std::vector<std::string> args = {"train", "--out", r.dir.string(), "--quiet"};
    if (has_ckpt) {
      args.push_back("--resume");
    } else {
      fs::remove_all(r.dir);  // a run that died before its first checkpoint starts over
      args.insert(args.end(), {"--config", c.train_config, "--seed", std::to_string(r.seed)});
      for (const auto& ov : r.overrides) args.insert(args.end(), {"--set", ov});
      for (const auto& ov : plan.train_overrides) args.insert(args.end(), {"--set", ov});
    }
    if (o.ranks > 1)  // every run a data-parallel training of its own (docs/distributed.md)
      args.insert(args.begin(), {"launch", "--nproc", std::to_string(o.ranks), "--"});
    pending.push_back({&r, args});
  }
  return pending;
}

// Training: one process per run, `jobs` at a time.
void train_runs(const AblateOptions& o, const std::vector<Training>& pending,
                AblationSummary& summary) {
  const std::string exe =
      o.executable.empty() ? fs::read_symlink("/proc/self/exe").string() : o.executable;
  ProgressMeter progress("ablate: train", static_cast<long long>(pending.size()), !o.quiet, 0.0);
  std::map<pid_t, const Run*> active;
  std::size_t next = 0, finished = 0;
  std::string failure;
  while (next < pending.size() || !active.empty()) {
    while (failure.empty() && next < pending.size() &&
           active.size() < static_cast<std::size_t>(o.jobs)) {
      const auto& [run, args] = pending[next++];
      fs::create_directories(run->dir.parent_path());
      const fs::path log = run->dir.string() + ".log";
      active[spawn(exe, args, log)] = run;
    }
    if (active.empty()) break;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) throw Error("ablate: waiting for a training process failed");
    const auto it = active.find(pid);
    if (it == active.end()) continue;
    const Run* run = it->second;
    active.erase(it);
    ++finished;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      if (failure.empty())
        failure =
            "ablate: training " + run->dir.string() + " failed; see " + run->dir.string() + ".log";
    } else {
      ++summary.runs_trained;
    }
    progress.update(static_cast<long long>(finished),
                    run->variant + " seed " + std::to_string(run->seed) + " done");
  }
  if (!failure.empty()) throw Error(failure);
  progress.finish(std::to_string(summary.runs_trained) + " trained, " +
                  std::to_string(summary.runs_reused) + " reused");
}

struct EvalTask {
  const VariantSpec* variant;
  std::size_t run;
  std::string demand;
};

EvalOptions eval_options(const AblationConfig& c, const Plan& plan, const EvalTask& t) {
  EvalOptions eo;
  eo.run_dir = plan.runs[t.run].dir.string();
  eo.demand = t.demand;
  eo.seeds = c.eval_seeds;
  eo.first_seed = c.eval_first_seed;
  eo.episodes = c.eval_episodes;
  eo.steps = c.eval_steps;
  eo.min_crossed = c.min_crossed;
  eo.overrides = t.variant->eval;
  return eo;
}

// Everything an evaluation's result depends on, the trained run's checkpoint included (a
// resumed training changes it), so that a kept cell is reused only for the same evaluation.
std::string describe(const AblationConfig& c, const Plan& plan, const EvalTask& t) {
  const EvalOptions eo = eval_options(c, plan, t);
  const fs::path& dir = plan.runs[t.run].dir;
  std::ostringstream d;
  d << "command ablate\nsacrwb " << kVersion << " " << build_identity() << "\nvariant "
    << t.variant->label << "\nrun_dir " << eo.run_dir << "\nrun_config "
    << file_identity((dir / kConfigFile).string()) << "\nrun_checkpoint "
    << file_identity((dir / kCheckpointFile).string()) << "\ndemand " << eo.demand
    << "\ndemand_file " << file_identity(eo.demand) << "\nseeds " << eo.seeds << " from "
    << eo.first_seed << "\nepisodes " << eo.episodes << "\nsteps " << eo.steps << "\nmin_crossed "
    << eo.min_crossed << "\n";
  for (const auto& ov : eo.overrides) d << "override " << ov << "\n";
  return d.str();
}

// Evaluation: every task the results directory does not hold yet, `jobs` threads. Fills
// `reports` and returns every task's description, in order.
std::vector<std::string> evaluate_tasks(const AblateOptions& o, const AblationConfig& c,
                                        const Plan& plan, const std::vector<EvalTask>& tasks,
                                        ResultsDir& results, std::vector<EvalReport>& reports) {
  std::vector<std::string> descriptions;
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    descriptions.push_back(describe(c, plan, tasks[i]));
    if (auto kept = results.finished_cell(descriptions.back()))
      reports[i] = std::move(*kept);
    else
      todo.push_back(i);
  }
  const std::size_t reused_evals = tasks.size() - todo.size();
  if (!o.quiet && reused_evals > 0)
    std::cerr << resume_note("ablate: eval", reused_evals, tasks.size(), o.out_dir) << "\n";
  ProgressMeter eval_progress("ablate: eval", static_cast<long long>(todo.size()), !o.quiet, 0.0);
  std::mutex progress_mutex;
  std::size_t evaluated = 0;
  parallel_for(todo.size(), static_cast<std::size_t>(o.jobs), [&](std::size_t k) {
    const std::size_t i = todo[k];
    const EvalTask& t = tasks[i];
    reports[i] = evaluate(eval_options(c, plan, t));
    results.keep_cell(descriptions[i], reports[i]);
    std::lock_guard<std::mutex> lock(progress_mutex);
    eval_progress.update(
        static_cast<long long>(++evaluated),
        t.variant->label + " seed " + std::to_string(plan.runs[t.run].seed) + " " + t.demand);
  });
  eval_progress.finish(std::to_string(todo.size()) + " evaluations" +
                       (reused_evals ? ", " + std::to_string(reused_evals) + " reused" : ""));
  return descriptions;
}

using Combined = std::map<std::pair<std::string, std::string>, EvalReport>;

// Table: (variant, demand) rows across training seeds, as CSV and as markdown (the table
// demand's first); returns the table demand's markdown table.
std::string write_tables(const AblationConfig& c, const std::vector<std::string>& demands,
                         const std::vector<VariantSpec>& specs, const std::vector<EvalTask>& tasks,
                         const std::vector<EvalReport>& reports, ResultsDir& results) {
  std::vector<std::string> variants;
  for (const auto& v : specs) variants.push_back(v.label);
  Combined combined;
  for (const auto& v : specs)
    for (const auto& d : demands) {
      std::vector<const EvalReport*> of_variant;
      for (std::size_t i = 0; i < tasks.size(); ++i)
        if (tasks[i].variant == &v && tasks[i].demand == d) of_variant.push_back(&reports[i]);
      combined[{v.label, d}] = combine(of_variant);
    }
  CsvText csv;
  std::vector<std::string> header = {"variant", "demand", "demand_vph"};
  for (const auto& col : eval_columns()) header.push_back(col);
  csv.header(header);
  for (const auto& v : variants)
    for (const auto& d : demands) {
      const EvalReport& r = combined[{v, d}];
      csv << v << d << r.demand_vph;
      write_eval_columns(csv, r);
      csv.end_row();
    }
  results.write("table.csv", csv.str());
  auto table_at = [&](const std::string& d) {
    std::vector<const EvalReport*> rows;
    for (const auto& v : variants) rows.push_back(&combined[{v, d}]);
    return markdown_table(rows, variants, "variant");
  };
  const std::string table_md = table_at(c.table_demand);
  std::ostringstream md;
  md << "Each variant trained on seeds " << c.seeds << " (" << c.train_config
     << (c.train_overrides.empty() ? "" : ", " + c.train_overrides) << "); each run evaluated on "
     << c.eval_seeds << " seeds x " << c.eval_episodes << " episodes x " << c.eval_steps
     << " steps; mean ± Student-t 95% half-width across training seeds, collision rate with the "
        "Wilson 95% interval of the pooled counts.\n\n### "
     << c.table_demand << " demand (Table III)\n\n"
     << table_md;
  for (const auto& d : demands)
    if (d != c.table_demand) md << "\n### " << d << " demand\n\n" << table_at(d);
  results.write("table.md", md.str());
  return table_md;
}

// risk_eval.csv: the ground-truth evaluation of every trained predictor, one row per seed;
// and the attention and sensitivity analyses of each predictor's first run.
void write_analyses(const std::vector<VariantSpec>& specs, const Plan& plan, ResultsDir& results) {
  std::ostringstream risk_eval;
  risk_eval << "variant,seed,auc,safe_ranked_lower,ece,decisive_situations,auc_all,within_auc\n";
  risk_eval.precision(6);
  for (const auto& spec : specs) {
    // Once per trained predictor: the first variant trained that way, its first seed.
    const std::string& v = spec.label;
    if (spec.base == "no-risk" || plan.trained_as.at(spec.training_key()) != v) continue;
    const Run& first = plan.runs[plan.runs_of(spec).front()];
    analyze_attention(first.dir.string(), -1);
    analyze_sensitivity(first.dir.string());
    for (std::size_t k : plan.runs_of(spec)) {
      RiskEvalOptions quiet;
      quiet.progress = false;
      const RiskEvalReport r = analyze_risk_eval(plan.runs[k].dir.string(), quiet);
      risk_eval << v << ',' << plan.runs[k].seed << ',' << r.auc << ',' << r.safe_ranked_lower
                << ',' << r.ece << ',' << r.decisive_situations << ',' << r.auc_all << ','
                << r.within_auc << '\n';
    }
    for (const auto& f : fs::directory_iterator(first.dir / "analysis"))
      if (f.is_regular_file())
        results.write("analysis/" + v + "/" + f.path().filename().string(),
                      read_file(f.path().string()));
  }
  results.write("risk_eval.csv", risk_eval.str());
}

}  // namespace

AblationSummary run_ablation(const AblateOptions& o) {
  if (o.out_dir.empty()) throw ConfigError("", "", "--out: a results directory is required");
  if (o.jobs < 1) throw ConfigError("", "", "--jobs: must be at least 1");
  if (o.ranks < 1) throw ConfigError("", "", "--ranks: must be at least 1");
  AblationFile file;
  const auto visit = config::visitor_of(file);
  load_command_config(o.config_path, o.overrides, visit, "ablate", "ablation", training_key_hint);
  const AblationConfig& c = file.ablation;
  const AblationConfig::Lists lists = c.lists();
  const std::vector<VariantSpec> specs = variant_specs(lists.variants);
  check_overrides(c, lists, specs);

  const fs::path out(o.out_dir);
  const Plan plan = plan_runs(c, lists, specs, out);
  refuse_runs_without_weights(o, plan);
  // Claimed (and its writability checked) before the first training.
  const std::string config_text = config::to_toml(visit);
  ResultsDir results(
      o.out_dir, "ablate", config_text,
      [&](const std::string& text) { return ablation_config_differences(text, visit); },
      o.overwrite);
  fs::create_directories(out / "runs");

  AblationSummary summary;
  train_runs(o, pending_trainings(o, c, plan, summary), summary);

  // Every variant's runs at every demand (with its evaluation overrides).
  std::vector<EvalTask> tasks;
  for (const auto& v : specs)
    for (std::size_t k : plan.runs_of(v))
      for (const auto& d : lists.demands) tasks.push_back({&v, k, d});
  std::vector<EvalReport> reports(tasks.size());
  const std::vector<std::string> descriptions = evaluate_tasks(o, c, plan, tasks, results, reports);

  summary.table_md = write_tables(c, lists.demands, specs, tasks, reports, results);
  for (const auto& v : specs) {
    std::vector<Run> of_variant;
    for (std::size_t k : plan.runs_of(v)) of_variant.push_back(plan.runs[k]);
    results.write("curves/" + v.label + ".csv", curves_csv(of_variant));
  }
  if (c.analyze) write_analyses(specs, plan, results);
  results.finish(descriptions);
  return summary;
}

}  // namespace sacrwb::experiment
