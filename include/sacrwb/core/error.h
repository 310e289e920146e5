// Error types of sacrwb. Every user-facing failure is an Error with a message that says what
// was wrong and what is allowed; InputError marks the user's input as the cause, and ConfigError
// also carries the file, line and key.
#pragma once

#include <stdexcept>
#include <string>

namespace sacrwb {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad input: a file, flag or value the user gave that sacrwb cannot use (a missing or corrupt
// file, a value out of range). The CLI exits 2 for it, 1 for every other failure.
class InputError : public Error {
 public:
  using Error::Error;
};

// A bad configuration value. `where` is "FILE:LINE" for a file, "--set" for an override, or
// empty for a value set in code.
class ConfigError : public InputError {
 public:
  ConfigError(std::string where, std::string key, std::string message)
      : InputError(compose(where, key, message)), where_(std::move(where)), key_(std::move(key)) {}
  const std::string& where() const { return where_; }
  const std::string& key() const { return key_; }

 private:
  static std::string compose(const std::string& where, const std::string& key,
                             const std::string& message) {
    std::string out = where.empty() ? std::string() : where + ": ";
    if (!key.empty()) out += "key '" + key + "': ";
    return out + message;
  }
  std::string where_;
  std::string key_;
};

}  // namespace sacrwb
