#pragma once
/// @file
/// The one place TOML is read. A TomlTable wraps one TOML table, remembers which keys were read,
/// and turns every problem into a ConfigError whose message names the file, line and key.
/// Call finish() after reading a table: any key that was not read is an "unknown key" error.
///
/// Units: keys carry their unit as a suffix (e.g. `gyro_bias_sigma_dph`); callers convert once
/// with navmc::units. get_* functions return the raw value in the key's unit.

#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace navmc {

/// Bad configuration: the message already names the file, line and key.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A problem found after parsing (e.g. an outage past the end of the trajectory), with the dotted
/// TOML key it belongs to (e.g. "gnss.outage[0].start_s"), so the caller can name its line.
struct ConfigIssue {
  std::string key;
  std::string message;
};

/// Where a configuration came from: its file name and the line of every key (dotted paths, array
/// elements as `name[i]`), so checks that run after parsing can still say "file:line: key 'k'".
struct ConfigSource {
  std::string file;  ///< as given to the parser ("" for a scenario built in code)
  std::shared_ptr<const std::map<std::string, long>> lines;
  /// "file:line: key 'k'" (or without the line if `key` is not in the file).
  std::string where(const std::string& key) const;
  /// ConfigError "where(issue.key): issue.message".
  [[noreturn]] void fail(const ConfigIssue& issue) const;
};

class TomlTable {
 public:
  /// Parse a file; syntax errors become ConfigError with file and line.
  static TomlTable parse_file(const std::string& path);
  /// Parse text; `name` stands for the file name in messages.
  static TomlTable parse_string(const std::string& text, const std::string& name);

  bool has(const std::string& key) const;
  /// Keys present in this table, in file order.
  std::vector<std::string> keys() const;

  double get_double(const std::string& key) const;  ///< required; integers accepted
  double get_double(const std::string& key, double fallback) const;
  std::optional<double> find_double(const std::string& key) const;
  long long get_int(const std::string& key) const;
  long long get_int(const std::string& key, long long fallback) const;
  bool get_bool(const std::string& key, bool fallback) const;
  std::string get_string(const std::string& key) const;
  std::string get_string(const std::string& key, const std::string& fallback) const;
  std::vector<double> get_double_array(const std::string& key) const;
  std::vector<double> get_double_array(const std::string& key, std::vector<double> fallback) const;
  std::vector<std::string> get_string_array(const std::string& key) const;

  TomlTable table(const std::string& key) const;  ///< required sub-table
  std::optional<TomlTable> find_table(const std::string& key) const;
  std::vector<TomlTable> array_of_tables(const std::string& key) const;  ///< [[key]]; empty if absent

  /// Throws ConfigError naming the first key that was never read (with its line).
  void finish() const;

  /// "file:line: key 'k'" prefix for a caller's own error about `key` (e.g. a range check).
  std::string where(const std::string& key) const;
  /// Throw ConfigError "where(key): message".
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  /// Throw "required key is missing", naming the unread keys of this table that look like a
  /// misspelling of `key` (edit distance), with their lines.
  [[noreturn]] void fail_missing(const std::string& key) const;
  /// For an unknown `key`: "did you mean 'k'?" with the nearest key this table was asked for
  /// (edit distance), or the list of those keys when none is close; "" if none was asked.
  std::string suggestion(const std::string& key) const;

  /// Name of the source this table came from: the path given to parse_file() or the `name`
  /// given to parse_string() (sub-tables keep it). Prefixes a caller's own error messages that
  /// concern the whole file rather than one key (for one key, use where()).
  const std::string& source_name() const;
  /// The file name and the line of every key of this table and its sub-tables (full paths).
  ConfigSource source() const;

  struct Impl;

 private:
  explicit TomlTable(std::shared_ptr<Impl> impl);
  std::shared_ptr<Impl> impl_;
};

/// A string key with a fixed set of values, mapped to an enum: `fallback` when the key is absent;
/// a value not in `options` fails naming the key, its line and every allowed value.
template <typename Enum, std::size_t N>
Enum get_choice(const TomlTable& t, const std::string& key, Enum fallback,
                const std::pair<const char*, Enum> (&options)[N]) {
  if (!t.has(key)) return fallback;
  const std::string v = t.get_string(key);
  std::string allowed;
  for (const auto& [name, value] : options) {
    if (v == name) return value;
    if (!allowed.empty()) allowed.append(", ");
    allowed.append("\"").append(name).append("\"");
  }
  t.fail(key, "unknown value \"" + v + "\" (allowed: " + allowed + ")");
}

}  // namespace navmc
