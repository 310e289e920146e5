#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <new>
#include <string>

#include "commands.h"
#include "sacrwb/core/data_path.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/version.h"
#include "sacrwb/sim/config.h"

namespace sacrwb::cli {

namespace {

// Plain decimal only: CLI11 converts with strtoll(base 0), which reads "0x10" as 16 and "010"
// as 8, and clamps an overflow to the largest value instead of failing.
bool parse_plain_integer(const std::string& text, long long& v) {
  if (text.empty() || (text.size() > 1 && text[0] == '0') || text.rfind("-0", 0) == 0) return false;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  return ec == std::errc() && p == text.data() + text.size();
}

CLI::Validator seconds_at_least(double lo, bool inclusive, const std::string& what) {
  return CLI::Validator(
      [lo, inclusive, what](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v) || v < lo || (!inclusive && v == lo))
          return "'" + text + "' is not a finite number of seconds " + what;
        return "";
      },
      "SECONDS " + what);
}

}  // namespace

CLI::Validator integer_in(long long lo, long long hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        long long v = 0;
        if (!parse_plain_integer(text, v) || v < lo || v > hi)
          return "'" + text + "' is not a plain decimal integer in " + range;
        return "";
      },
      "INT in " + range);
}

CLI::Validator seed_range() { return integer_in(0, std::numeric_limits<long long>::max()); }

std::string input_path(std::string path) { return find_data(path); }
std::string demand_input(std::string demand) {
  return sim::is_demand_preset(demand) ? demand : find_data(demand);
}

CLI::Validator positive_seconds() { return seconds_at_least(0.0, false, "> 0"); }
CLI::Validator nonnegative_seconds() { return seconds_at_least(0.0, true, ">= 0"); }

CLI::Validator positive_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v) || v <= 0)
          return "'" + text + "' is not a finite number > 0";
        return "";
      },
      "NUMBER > 0");
}

namespace {

// Every integer option that has no range of its own still takes plain decimal only.
void check_plain_integers(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    check_plain_integers(*sub);
    for (CLI::Option* opt : sub->get_options()) {
      const std::string type = opt->get_type_name();
      if (type != "INT" && type != "UINT") continue;
      const bool is_unsigned = type == "UINT";
      opt->check(CLI::Validator(
          [is_unsigned](std::string& text) -> std::string {
            long long v = 0;
            if (!parse_plain_integer(text, v) || (is_unsigned && v < 0))
              return "'" + text + "' is not a plain decimal integer" +
                     (is_unsigned ? " >= 0" : "") + " (at most " +
                     std::to_string(std::numeric_limits<long long>::max()) + ")";
            return "";
          },
          ""));
    }
  }
}

// The subcommand named on the command line ("" when none is).
std::string subcommand_of(const CLI::App& app, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.empty() || arg[0] == '-') continue;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
      if (sub->check_name(arg)) return arg;
  }
  return "";
}

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.rfind(prefix, 0) == 0;
}

// CLI11's texts ("At Most 1 required but received 2") as a line that names the flag and says
// what to do. Validators' own texts already do; they pass through as they are.
std::string explain(const CLI::ParseError& e, const std::string& sub, const std::string& commands) {
  const std::string what = e.what();
  const std::string command = sub.empty() ? "sacrwb" : "sacrwb " + sub;
  const std::string help = "; run '" + command + " --help' for the options";
  const auto colon = what.find(": ");
  const std::string flag = colon == std::string::npos ? "" : what.substr(0, colon);
  const std::string rest = colon == std::string::npos ? what : what.substr(colon + 2);
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e)) {
    if (starts_with(rest, "At Most "))
      return flag + ": given more than once (" + rest.substr(rest.rfind(' ') + 1) +
             " values); give it once";
    if (starts_with(rest, "At least ") || rest.find("required") != std::string::npos)
      return flag + ": needs a value" + help;
    return what + help;
  }
  if (dynamic_cast<const CLI::ExtrasError*>(&e)) {
    const std::string args = what.substr(what.find(": ") + 2);
    if (starts_with(args, "-")) return command + ": unknown option '" + args + "'" + help;
    return command + ": unexpected argument '" + args + "'" + help;
  }
  if (dynamic_cast<const CLI::RequiredError*>(&e)) {
    if (what == "A subcommand is required" || starts_with(what, "A subcommand"))
      return "sacrwb: give a command, one of: " + commands + "; run 'sacrwb --help'";
    return command + ": " + what + help;
  }
  if (dynamic_cast<const CLI::ConversionError*>(&e)) {
    if (starts_with(what, "Could not convert: ")) {
      const std::string item = what.substr(19);
      const auto eq = item.find(" = ");
      if (eq != std::string::npos)
        return item.substr(0, eq) + ": '" + item.substr(eq + 3) + "' is not a valid value" + help;
    }
    return command + ": " + what + help;
  }
  if (dynamic_cast<const CLI::ValidationError*>(&e)) return what;
  return command + ": " + what + help;
}

// std::filesystem's "filesystem error: cannot create directories: Permission denied [DIR]" as
// "cannot create directories 'DIR': permission denied; ...".
std::string explain(const std::filesystem::filesystem_error& e) {
  std::string op = e.what();
  const std::string prefix = "filesystem error: ";
  if (starts_with(op, prefix)) op = op.substr(prefix.size());
  const std::string reason = e.code().message();
  if (const auto at = op.find(": " + reason); at != std::string::npos) op = op.substr(0, at);
  std::string out = op;
  if (!e.path1().empty()) out += " '" + e.path1().string() + "'";
  if (!e.path2().empty()) out += " -> '" + e.path2().string() + "'";
  std::string lower = reason;
  if (!lower.empty())
    lower[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(lower[0])));
  return out + ": " + lower + "; give a path you can write to (or fix its permissions)";
}

// Failures that a path the user gave explains (exit 2), as opposed to a failing machine.
bool user_path_error(const std::error_code& ec) {
  return ec == std::errc::permission_denied || ec == std::errc::not_a_directory ||
         ec == std::errc::file_exists || ec == std::errc::read_only_file_system ||
         ec == std::errc::no_such_file_or_directory || ec == std::errc::is_a_directory ||
         ec == std::errc::operation_not_permitted || ec == std::errc::filename_too_long;
}

}  // namespace

namespace {

// A failure's text for the user: LibTorch's errors carry a C++ backtrace and an assertion's
// source location, which say nothing to a user; a failed allocation says so in plain words.
std::string failure_text(std::string text) {
  for (const char* tail : {"\nException raised from", "\nframe #"}) {
    const std::size_t at = text.find(tail);
    if (at != std::string::npos) text.erase(at);
  }
  const std::string alloc = "can't allocate memory: you tried to allocate ";
  const std::size_t a = text.find(alloc);
  if (a != std::string::npos) {
    const std::size_t from = a + alloc.size();
    const std::size_t to = text.find(' ', from);
    return "out of memory: an allocation of " + text.substr(from, to - from) +
           " bytes failed; try a smaller run (a smaller replay, batch or network), or raise the "
           "memory limit";
  }
  if (text.rfind("[enforce fail at ", 0) == 0) {
    const std::size_t close = text.find("] ");
    if (close != std::string::npos) text.erase(0, close + 2);
  }
  return text;
}

}  // namespace

int main_entry(int argc, char** argv) {
  CLI::App app{"sacrwb: risk-aware Soft Actor-Critic for unsignalized intersections"};
  app.set_version_flag("--version",
                       std::string("sacrwb ") + kVersion + " (commit " + build_commit() + ")");
  app.require_subcommand(1);
  const Runner simulate = add_simulate(app);
  const Runner config = add_config(app);
  const Runner train = add_train(app);
  const Runner eval = add_eval(app);
  const Runner export_model = add_export(app);
  const Runner analyze = add_analyze(app);
  const Runner compare = add_compare(app);
  const Runner crosscheck = add_crosscheck(app);
  const Runner ablate = add_ablate(app);
  const Runner report = add_report(app);
  const Runner replay = add_replay(app);
  const Runner launch = add_launch(app);
  check_plain_integers(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string commands;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
      commands += (commands.empty() ? "" : ", ") + sub->get_name();
    std::cerr << "sacrwb: error: " << explain(e, subcommand_of(app, argc, argv), commands) << "\n";
    return kExitUsage;
  }
  try {
    if (app.got_subcommand("simulate")) return simulate();
    if (app.got_subcommand("config")) return config();
    if (app.got_subcommand("train")) return train();
    if (app.got_subcommand("eval")) return eval();
    if (app.got_subcommand("export")) return export_model();
    if (app.got_subcommand("analyze")) return analyze();
    if (app.got_subcommand("compare")) return compare();
    if (app.got_subcommand("crosscheck")) return crosscheck();
    if (app.got_subcommand("ablate")) return ablate();
    if (app.got_subcommand("report")) return report();
    if (app.got_subcommand("replay")) return replay();
    if (app.got_subcommand("launch")) return launch();
  } catch (const InputError& e) {
    std::cerr << "sacrwb: error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << "sacrwb: error: " << explain(e) << "\n";
    return user_path_error(e.code()) ? kExitUsage : kExitFailure;
  } catch (const std::bad_alloc&) {
    std::cerr << "sacrwb: error: out of memory (an allocation failed); try a smaller run, or "
                 "raise the memory limit\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "sacrwb: error: " << failure_text(e.what()) << "\n";
    return kExitFailure;
  }
  return kExitUsage;
}

}  // namespace sacrwb::cli
