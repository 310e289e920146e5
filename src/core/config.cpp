#include "sacrwb/core/config.h"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <string_view>

#include "sacrwb/core/data_path.h"
#include "sacrwb/core/error.h"

namespace sacrwb::config {
namespace {

namespace fs = std::filesystem;

std::string fmt_real(double v) {
  std::ostringstream os;
  os.precision(12);
  os << v;
  std::string s = os.str();
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string join(const std::vector<std::string>& items, const char* sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

std::string range_text(double lo, double hi) {
  return "[" + fmt_real(lo) + ", " + fmt_real(hi) + "]";
}
std::string range_text(std::int64_t lo, std::int64_t hi) {
  return "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
}

// Tracks the dotted path of the section being visited.
class PathTracker {
 public:
  void push(const char* name) { stack_.emplace_back(name); }
  void pop() { stack_.pop_back(); }
  std::string key(const char* leaf) const {
    std::string out;
    for (const auto& s : stack_) out += s + ".";
    return out + leaf;
  }
  std::string section() const { return join(stack_, "."); }

 private:
  std::vector<std::string> stack_;
};

void check_real(const std::string& where, const std::string& key, double v, double lo, double hi) {
  if (!std::isfinite(v) || v < lo || v > hi)
    throw ConfigError(where, key, "value " + fmt_real(v) + " is outside " + range_text(lo, hi));
}
void check_int(const std::string& where, const std::string& key, std::int64_t v, std::int64_t lo,
               std::int64_t hi) {
  if (v < lo || v > hi)
    throw ConfigError(where, key,
                      "value " + std::to_string(v) + " is outside " + range_text(lo, hi));
}
void check_choice(const std::string& where, const std::string& key, const std::string& v,
                  const std::vector<std::string>& allowed) {
  for (const auto& a : allowed)
    if (a == v) return;
  throw ConfigError(where, key, "value '" + v + "' is not one of: " + join(allowed, ", "));
}

[[noreturn]] void throw_bad_choice_impl(const std::string& key, const std::string& v,
                                        const std::vector<std::string>& allowed) {
  throw ConfigError("", key, "value '" + v + "' is not one of: " + join(allowed, ", "));
}

// ---- TOML reader ---------------------------------------------------------------------------

bool is_name(const std::string& v, const std::vector<std::string>& names) {
  return v.empty() || std::find(names.begin(), names.end(), v) != names.end();
}

std::vector<std::string> split_items(const std::string& list) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(list);
  while (std::getline(in, item, ',')) {
    const auto b = item.find_first_not_of(" \t");
    const auto e = item.find_last_not_of(" \t");
    out.push_back(b == std::string::npos ? std::string() : item.substr(b, e - b + 1));
  }
  return out;
}

class TomlReader final : public Visitor {
 public:
  // `base_dir`: the folder that relative paths of file keys resolve against ("" = the working
  // directory).
  TomlReader(const toml::table& root, std::string source, fs::path base_dir)
      : source_(std::move(source)), base_dir_(std::move(base_dir)) {
    frames_.push_back({&root, {}, {}});
  }

  void real(const char* key, double& value, double lo, double hi, const char*) override {
    const toml::node* n = take(key);
    if (!n) return;
    if (auto d = n->value<double>(); d && (n->is_floating_point() || n->is_integer())) {
      check_real(where(*n), path_.key(key), *d, lo, hi);
      value = *d;
      return;
    }
    type_error(*n, key, "a number");
  }
  void integer(const char* key, std::int64_t& value, std::int64_t lo, std::int64_t hi,
               const char*) override {
    const toml::node* n = take(key);
    if (!n) return;
    if (!n->is_integer()) type_error(*n, key, "an integer");
    const std::int64_t v = *n->value<std::int64_t>();
    check_int(where(*n), path_.key(key), v, lo, hi);
    value = v;
  }
  void flag(const char* key, bool& value, const char*) override {
    const toml::node* n = take(key);
    if (!n) return;
    if (!n->is_boolean()) type_error(*n, key, "true or false");
    value = *n->value<bool>();
  }
  void choice(const char* key, std::string& value, const std::vector<std::string>& allowed,
              const char*) override {
    const toml::node* n = take(key);
    if (!n) return;
    if (!n->is_string()) type_error(*n, key, "a string, one of: " + join(allowed, ", "));
    const std::string v = *n->value<std::string>();
    check_choice(where(*n), path_.key(key), v, allowed);
    value = v;
  }
  void text(const char* key, std::string& value, const char*) override {
    const toml::node* n = take(key);
    if (!n) return;
    if (!n->is_string()) type_error(*n, key, "a string");
    value = *n->value<std::string>();
  }
  void file(const char* key, std::string& value, const std::vector<std::string>& names,
            const char*) override {
    const toml::node* n = take(key);
    if (!n) return;
    if (!n->is_string()) type_error(*n, key, "a string");
    const std::string v = *n->value<std::string>();
    value = is_name(v, names) ? v : resolve(*n, key, v);
  }
  void file_list(const char* key, std::string& value, const std::vector<std::string>& names,
                 const char*) override {
    const toml::node* n = take(key);
    if (!n) return;
    if (!n->is_string()) type_error(*n, key, "a string");
    std::string out;
    bool first = true;
    for (const std::string& item : split_items(*n->value<std::string>())) {
      out += (first ? "" : ",") + (is_name(item, names) ? item : resolve(*n, key, item));
      first = false;
    }
    value = out;
  }
  void begin_section(const char* name, const char*) override {
    const toml::table* parent = frames_.back().table;
    const toml::table* sub = nullptr;
    frames_.back().known.emplace_back(name);
    if (parent) {
      if (const toml::node* n = parent->get(name)) {
        frames_.back().consumed.insert(name);
        sub = n->as_table();
        if (!sub) type_error(*n, name, "a table [" + path_.key(name) + "]");
      }
    }
    path_.push(name);
    frames_.push_back({sub, {}, {}});
  }
  void end_section() override {
    reject_unknown();
    frames_.pop_back();
    path_.pop();
  }
  // Called once after the root's visit.
  void finish() { reject_unknown(); }

 private:
  struct Frame {
    const toml::table* table;
    std::set<std::string> consumed;
    std::vector<std::string> known;
  };

  const toml::node* take(const char* key) {
    Frame& f = frames_.back();
    f.known.emplace_back(key);
    if (!f.table) return nullptr;
    const toml::node* n = f.table->get(key);
    if (n) f.consumed.insert(key);
    return n;
  }
  std::string where(const toml::node& n) const {
    return source_ + ":" + std::to_string(n.source().begin.line);
  }
  // A path of the file, relative ones against base_dir_; it must name a file.
  // Not found there, a relative path is looked up in the data search path (core/data_path.h).
  std::string resolve(const toml::node& n, const char* key, const std::string& v) const {
    const fs::path given(v);
    fs::path path = given.is_relative() ? (base_dir_ / given).lexically_normal() : given;
    std::error_code ec;
    fs::file_type type = fs::status(path, ec).type();
    if (type == fs::file_type::not_found && given.is_relative()) {
      const fs::path found = find_data(v);
      if (found != given) {
        path = found;
        type = fs::status(path, ec).type();
      }
    }
    const std::string shown =
        given.is_relative() && !base_dir_.empty()
            ? "'" + v + "' (relative paths resolve against the TOML file's folder: '" +
                  path.string() + "', then the data search path)"
            : "'" + v + "'" + data_search_note(v);
    if (type == fs::file_type::directory)
      throw ConfigError(where(n), path_.key(key), shown + " is a directory, expected a file");
    if (type == fs::file_type::not_found || ec)
      throw ConfigError(where(n), path_.key(key), "no such file " + shown);
    return path.string();
  }
  [[noreturn]] void type_error(const toml::node& n, const char* key, const std::string& want) {
    std::ostringstream got;
    got << n.type();
    throw ConfigError(where(n), path_.key(key), "expected " + want + ", got " + got.str());
  }
  void reject_unknown() {
    Frame& f = frames_.back();
    if (!f.table) return;
    for (const auto& [k, node] : *f.table) {
      const std::string key(k.str());
      if (f.consumed.count(key)) continue;
      std::vector<std::string> known = f.known;
      throw ConfigError(where(node), path_.key(key.c_str()),
                        "unknown key; allowed here: " + join(known, ", "));
    }
  }

  std::string source_;
  fs::path base_dir_;
  PathTracker path_;
  std::vector<Frame> frames_;
};

// ---- overrides ---------------------------------------------------------------------------

class OverrideApplier final : public Visitor {
 public:
  OverrideApplier(std::string key, std::string value)
      : target_(std::move(key)), value_(std::move(value)) {}

  void real(const char* key, double& v, double lo, double hi, const char*) override {
    if (!match(key)) return;
    double d = 0;
    const char* b = value_.data();
    const char* e = b + value_.size();
    char* end = nullptr;
    d = std::strtod(b, &end);
    if (value_.empty() || end != e) fail("expected a number, got '" + value_ + "'");
    check_real(kWhere, target_, d, lo, hi);
    v = d;
  }
  void integer(const char* key, std::int64_t& v, std::int64_t lo, std::int64_t hi,
               const char*) override {
    if (!match(key)) return;
    std::int64_t i = 0;
    auto [p, ec] = std::from_chars(value_.data(), value_.data() + value_.size(), i);
    if (ec != std::errc() || p != value_.data() + value_.size())
      fail("expected an integer, got '" + value_ + "'");
    check_int(kWhere, target_, i, lo, hi);
    v = i;
  }
  void flag(const char* key, bool& v, const char*) override {
    if (!match(key)) return;
    if (value_ == "true" || value_ == "1")
      v = true;
    else if (value_ == "false" || value_ == "0")
      v = false;
    else
      fail("expected true or false, got '" + value_ + "'");
  }
  void choice(const char* key, std::string& v, const std::vector<std::string>& allowed,
              const char*) override {
    if (!match(key)) return;
    check_choice(kWhere, target_, value_, allowed);
    v = value_;
  }
  void text(const char* key, std::string& v, const char*) override {
    if (!match(key)) return;
    v = value_;
  }
  // A relative path missing from the working directory is looked up in the data search path.
  void file(const char* key, std::string& v, const std::vector<std::string>& names,
            const char*) override {
    if (!match(key)) return;
    v = is_name(value_, names) ? value_ : find_data(value_);
  }
  void file_list(const char* key, std::string& v, const std::vector<std::string>& names,
                 const char*) override {
    if (!match(key)) return;
    std::string out;
    for (const std::string& item : split_items(value_))
      out += (out.empty() ? "" : ",") + (is_name(item, names) ? item : find_data(item));
    v = out;
  }
  void begin_section(const char* name, const char*) override { path_.push(name); }
  void end_section() override { path_.pop(); }

  bool matched() const { return matched_; }
  std::vector<std::string> keys_seen;

 private:
  static constexpr const char* kWhere = "--set";
  bool match(const char* key) {
    const std::string full = path_.key(key);
    keys_seen.push_back(full);
    if (full != target_) return false;
    matched_ = true;
    return true;
  }
  [[noreturn]] void fail(const std::string& msg) { throw ConfigError(kWhere, target_, msg); }

  std::string target_;
  std::string value_;
  PathTracker path_;
  bool matched_ = false;
};

// ---- range checks, description, writer ---------------------------------------------------

class Describer final : public Visitor {
 public:
  // absolute_paths: write file keys as absolute paths (the resolved-config file, which is read
  // back from another folder).
  explicit Describer(bool absolute_paths = false) : absolute_paths_(absolute_paths) {}

  void real(const char* key, double& v, double lo, double hi, const char* doc) override {
    add(key, fmt_real(v), range_text(lo, hi), doc);
  }
  void integer(const char* key, std::int64_t& v, std::int64_t lo, std::int64_t hi,
               const char* doc) override {
    add(key, std::to_string(v), range_text(lo, hi), doc);
  }
  void flag(const char* key, bool& v, const char* doc) override {
    add(key, v ? "true" : "false", "true|false", doc);
  }
  void choice(const char* key, std::string& v, const std::vector<std::string>& allowed,
              const char* doc) override {
    add(key, "\"" + v + "\"", join(allowed, "|"), doc);
  }
  void text(const char* key, std::string& v, const char* doc) override {
    add(key, "\"" + v + "\"", "text", doc);
  }
  void file(const char* key, std::string& v, const std::vector<std::string>& names,
            const char* doc) override {
    add(key, toml_string(is_name(v, names) ? v : shown_path(v)),
        names.empty() ? "a file path" : join(names, "|") + " or a file path", doc);
  }
  void file_list(const char* key, std::string& v, const std::vector<std::string>& names,
                 const char* doc) override {
    std::string out;
    bool first = true;
    for (const std::string& item : split_items(v)) {
      out += (first ? "" : ",") + (is_name(item, names) ? item : shown_path(item));
      first = false;
    }
    add(key, toml_string(out), "a comma-separated list of " + join(names, "|") + " or file paths",
        doc);
  }
  void begin_section(const char* name, const char* doc) override {
    path_.push(name);
    sections.push_back({path_.section(), doc});
  }
  void end_section() override { path_.pop(); }

  struct SectionDoc {
    std::string name, doc;
  };
  std::vector<KeyDoc> keys;
  std::vector<SectionDoc> sections;

 private:
  void add(const char* key, std::string value, std::string allowed, const char* doc) {
    keys.push_back({path_.key(key), std::move(value), std::move(allowed), doc});
  }
  std::string shown_path(const std::string& v) const {
    if (!absolute_paths_) return v;
    std::error_code ec;
    const fs::path abs = fs::absolute(v, ec);
    return ec ? v : abs.lexically_normal().string();
  }
  // A basic TOML string: paths may hold a quote or a backslash.
  static std::string toml_string(const std::string& v) {
    std::string out = "\"";
    for (char c : v) {
      if (c == '"' || c == '\\') out += '\\';
      out += c;
    }
    return out + "\"";
  }
  bool absolute_paths_;
  PathTracker path_;
};

class RangeChecker final : public Visitor {
 public:
  void real(const char* key, double& v, double lo, double hi, const char*) override {
    check_real("", path_.key(key), v, lo, hi);
  }
  void integer(const char* key, std::int64_t& v, std::int64_t lo, std::int64_t hi,
               const char*) override {
    check_int("", path_.key(key), v, lo, hi);
  }
  void flag(const char*, bool&, const char*) override {}
  void choice(const char* key, std::string& v, const std::vector<std::string>& allowed,
              const char*) override {
    check_choice("", path_.key(key), v, allowed);
  }
  void text(const char*, std::string&, const char*) override {}
  void begin_section(const char* name, const char*) override { path_.push(name); }
  void end_section() override { path_.pop(); }

 private:
  PathTracker path_;
};

void load_table(const toml::table& table, const std::string& source, const fs::path& base_dir,
                const Visit& visit) {
  TomlReader reader(table, source, base_dir);
  visit(reader);
  reader.finish();
}

bool starts_with(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

// toml++'s description of a syntax error as a line that says what to change.
std::string explain_toml_error(std::string_view d) {
  // "Error while parsing key-value pair: ...": the part after it says what is wrong.
  if (starts_with(d, "Error while parsing ")) {
    const auto colon = d.find(": ");
    if (colon != std::string_view::npos) d = d.substr(colon + 2);
  }
  if (starts_with(d, "cannot redefine existing table '")) {
    const std::string name(d.substr(32, d.find('\'', 32) - 32));
    return "table [" + name + "] appears twice; TOML allows each table once: merge the two";
  }
  if (starts_with(d, "cannot redefine existing ")) {
    const auto q = d.find('\'');
    const auto q2 = q == std::string_view::npos ? q : d.find('\'', q + 1);
    if (q2 != std::string_view::npos) {
      const std::string name(d.substr(q + 1, q2 - q - 1));
      if (d.substr(q2 + 1).empty())
        return "key '" + name + "' is set twice in this table; TOML allows each key once: remove " +
               "one of the two lines";
      return "'" + name + "' is already a value; it cannot also be a table";
    }
  }
  if (d.find("could not determine value type") != std::string_view::npos ||
      starts_with(d, "expected a value"))
    return "not a TOML value (" + std::string(d) +
           "): quote text (profile = \"high\"), write numbers as 1.5 and flags as true or false";
  return "not valid TOML: " + std::string(d) + " (the syntax is at toml.io)";
}

}  // namespace

void load_toml_file(const std::string& given, const Visit& visit) {
  const std::string path = find_data(given);  // core/data_path.h
  // toml++ reads a directory as an empty file and names neither a missing file nor its path.
  std::error_code ec;
  const fs::file_type type = fs::status(path, ec).type();
  if (type == fs::file_type::directory)
    throw ConfigError(path, "", "is a directory; expected a TOML config file");
  if (type == fs::file_type::not_found)
    throw ConfigError(path, "",
                      "no such config file; expected a TOML file such as configs/quick.toml" +
                          data_search_note(given));
  if (ec) throw ConfigError(path, "", "cannot read the config file (" + ec.message() + ")");
  toml::table table;
  try {
    table = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    if (!src.begin) throw ConfigError(path, "", explain_toml_error(e.description()));
    throw ConfigError(path + ":" + std::to_string(src.begin.line), "",
                      explain_toml_error(e.description()));
  }
  load_table(table, path, fs::path(path).parent_path(), visit);
}

void load_toml_string(const std::string& text, const std::string& source_name, const Visit& visit) {
  toml::table table;
  try {
    table = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw ConfigError(source_name + ":" + std::to_string(e.source().begin.line), "",
                      explain_toml_error(e.description()));
  }
  load_table(table, source_name, {}, visit);
}

void apply_override(const std::string& assignment, const Visit& visit) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set", assignment, "expected key=value, e.g. world.dt_s=0.1");
  OverrideApplier applier(assignment.substr(0, eq), assignment.substr(eq + 1));
  visit(applier);
  if (!applier.matched())
    throw ConfigError("--set", assignment.substr(0, eq),
                      "unknown key; run 'sacrwb config' to list the keys (`sacrwb config compare` "
                      "and `sacrwb config ablation` those of the compare and ablation files)");
}

void check_ranges(const Visit& visit) {
  RangeChecker checker;
  visit(checker);
}

std::vector<KeyDoc> describe(const Visit& visit) {
  Describer d;
  visit(d);
  return d.keys;
}

std::string to_toml(const Visit& visit) {
  Describer d(/*absolute_paths=*/true);
  visit(d);
  std::ostringstream root, sections;
  std::string current;
  for (const auto& k : d.keys) {
    const auto dot = k.key.rfind('.');
    const std::string section = dot == std::string::npos ? "" : k.key.substr(0, dot);
    const std::string leaf = dot == std::string::npos ? k.key : k.key.substr(dot + 1);
    std::ostringstream& out = section.empty() ? root : sections;
    if (!section.empty() && section != current) {
      current = section;
      out << "\n";
      for (const auto& s : d.sections)
        if (s.name == section && !s.doc.empty()) out << "# " << s.doc << "\n";
      out << "[" << section << "]\n";
    }
    out << "# " << k.doc << " Allowed: " << k.allowed << ".\n" << leaf << " = " << k.value << "\n";
  }
  return root.str() + sections.str();
}

void throw_bad_choice(const std::string& key, const std::string& name,
                      const std::vector<std::string>& allowed) {
  throw_bad_choice_impl(key, name, allowed);
}

}  // namespace sacrwb::config
