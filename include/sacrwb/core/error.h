// Error types of sacrwb. Every user-facing failure is an Error with a message that says what
// was wrong and what is allowed; ConfigError also carries the file, line and key.
#pragma once

#include <stdexcept>
#include <string>

namespace sacrwb {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A bad configuration value. `where` is "FILE:LINE" for a file, "--set" for an override, or
// empty for a value set in code.
class ConfigError : public Error {
 public:
  ConfigError(std::string where, std::string key, std::string message)
      : Error(compose(where, key, message)), where_(std::move(where)), key_(std::move(key)) {}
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
