// Configuration plumbing: each component's config is a plain struct with in-class defaults
// that lists its keys once, in visit(Visitor&). Loading TOML, `--set key=value` overrides,
// range checks, the resolved-config file and the key reference all walk that one list, so a
// key cannot be documented in one place and forgotten in another (DESIGN.md section 13).
#pragma once

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <string>
#include <vector>

namespace sacrwb::config {

class Visitor {
 public:
  virtual ~Visitor() = default;
  virtual void real(const char* key, double& value, double lo, double hi, const char* doc) = 0;
  virtual void integer(const char* key, std::int64_t& value, std::int64_t lo, std::int64_t hi,
                       const char* doc) = 0;
  virtual void flag(const char* key, bool& value, const char* doc) = 0;
  virtual void choice(const char* key, std::string& value, const std::vector<std::string>& allowed,
                      const char* doc) = 0;
  // Free text, e.g. a file path.
  virtual void text(const char* key, std::string& value, const char* doc) = 0;
  virtual void begin_section(const char* name, const char* doc) = 0;
  virtual void end_section() = 0;

  template <class Section>
  void section(const char* name, Section& s, const char* doc) {
    begin_section(name, doc);
    s.visit(*this);
    end_section();
  }
};

// Anything with visit(Visitor&): a root config made of sections.
using Visit = std::function<void(Visitor&)>;

// Reads a TOML file into the config. Unknown keys, wrong types and out-of-range values throw
// ConfigError naming the file, line, key, value and what is allowed.
void load_toml_file(const std::string& path, const Visit& visit);
void load_toml_string(const std::string& text, const std::string& source_name, const Visit& visit);

// Applies one "section.key=value" override (the CLI's --set).
void apply_override(const std::string& assignment, const Visit& visit);

// Checks every value against its range/choices (for values set in code or by defaults).
void check_ranges(const Visit& visit);

// The resolved config as TOML, every key preceded by its documentation.
std::string to_toml(const Visit& visit);

struct KeyDoc {
  std::string key;      // "section.key"
  std::string value;    // current value as TOML
  std::string allowed;  // "[lo, hi]", "true|false" or "a|b|c"
  std::string doc;
};
std::vector<KeyDoc> describe(const Visit& visit);

template <class Root>
Visit visitor_of(Root& root) {
  return [&root](Visitor& v) { root.visit(v); };
}

}  // namespace sacrwb::config
