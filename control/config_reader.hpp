#pragma once
/// Strict reader for the control module's TOML sections ([control], [plant], [loop]).
///
/// The control module depends only on Eigen and toml++, so it carries its own small reader
/// instead of solver/core/config.hpp. It mirrors that reader's contract:
///  - every query checks type and range and records a KeyDoc (same fields as core::KeyDoc);
///  - every query writes the effective value (default filled in) into a resolved toml::table;
///  - finish() rejects keys that were never queried, suggesting the nearest known key;
///  - errors are control::ConfigError carrying the key path, the toml::source_region of the
///    offending node, the problem and the allowed values. The app formats them as
///    `FILE:LINE:COL: key.path: problem; allowed: ...`.
#include <toml++/toml.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace control {

/// Documentation record of one key; same fields as core::KeyDoc so the app can convert.
struct KeyDoc {
  std::string path;     ///< dotted path, e.g. "control.horizon"
  std::string type;     ///< "float", "integer", "boolean", "string", "array of float", ...
  std::string def;      ///< default as TOML text; empty = required
  std::string allowed;  ///< range or list of choices
  std::string doc;      ///< one-line description (with units)
};

/// A configuration error of the control module.
class ConfigError : public std::runtime_error {
 public:
  /// `where` is the source region of the offending node (or of its table when it is missing).
  ConfigError(std::string key_path, toml::source_region where, std::string problem,
              std::string allowed = "");
  const std::string& key_path() const { return m_key; }
  const toml::source_region& where() const { return m_where; }
  const std::string& problem() const { return m_problem; }
  const std::string& allowed() const { return m_allowed; }

 private:
  std::string m_key;
  toml::source_region m_where;
  std::string m_problem;
  std::string m_allowed;
};

/// Allowed numeric interval, closed or open at each end.
struct Interval {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  bool allow_inf = false;  ///< accept +-inf (used for "no limit")
  static Interval any() { return {}; }
  static Interval any_or_inf() { return {-HUGE_VAL, HUGE_VAL, false, false, true}; }
  static Interval positive() { return {0.0, HUGE_VAL, true, false}; }
  static Interval non_negative() { return {0.0, HUGE_VAL, false, false}; }
  static Interval closed(double a, double b) { return {a, b, false, false}; }
  static Interval left_open(double a, double b) { return {a, b, true, false}; }
  static Interval at_least(double a) { return {a, HUGE_VAL, false, false}; }
  bool contains(double v) const;
  std::string str() const;
};

/// Levenshtein distance between two words.
std::size_t edit_distance(std::string_view a, std::string_view b);

/// Reads one TOML table. Cheap to copy; copies share the set of known keys.
class Reader {
 public:
  /// `table` may be null (section absent: every key takes its default). `path` is the dotted
  /// path of the table; `resolved` receives the effective values; `docs` receives KeyDocs.
  /// `where` is used for errors about missing keys.
  Reader(const toml::table* table, std::string path, toml::table* resolved,
         std::vector<KeyDoc>* docs, toml::source_region where = {});

  const std::string& path() const { return m_path; }
  bool has(std::string_view key) const;

  double number(std::string_view key, std::optional<double> def, Interval range,
                std::string_view doc);
  long integer(std::string_view key, std::optional<long> def, Interval range, std::string_view doc);
  bool boolean(std::string_view key, std::optional<bool> def, std::string_view doc);
  std::string choice(std::string_view key, const std::vector<std::string>& allowed,
                     std::optional<std::string> def, std::string_view doc);
  /// Array of numbers. `sizes` lists the allowed lengths (empty: any length >= min_size).
  std::vector<double> numbers(std::string_view key, std::optional<std::vector<double>> def,
                              Interval range, std::string_view doc,
                              const std::vector<std::size_t>& sizes = {}, std::size_t min_size = 0);
  /// Array of arrays of numbers (rows); every row has `cols` entries when cols > 0.
  std::vector<std::vector<double>> rows(std::string_view key,
                                        std::optional<std::vector<std::vector<double>>> def,
                                        std::size_t cols, std::string_view doc);
  /// Sub-table (absent: an empty reader whose keys take defaults).
  Reader sub(std::string_view key, std::string_view doc);

  /// Throws if any of `keys` is present: they belong to another variant (`because`).
  void reject(const std::vector<std::string>& keys, const std::string& because) const;
  /// Rejects keys that were never queried (with a did-you-mean suggestion).
  void finish() const;
  [[noreturn]] void fail(std::string_view key, const std::string& problem,
                         const std::string& allowed = "") const;
  /// Throws for entry `index` of the array `key`: key path `key[index]`, the entry's source
  /// region (the key's when the entry does not exist).
  [[noreturn]] void fail_at(std::string_view key, std::size_t index, const std::string& problem,
                            const std::string& allowed = "") const;

 private:
  const toml::node* node(std::string_view key) const;
  toml::source_region where(std::string_view key) const;
  std::string key_path(std::string_view key) const;
  void record(std::string_view key, std::string type, std::string def, std::string allowed,
              std::string_view doc);
  double as_number(std::string_view key, const toml::node& n, Interval range) const;

  const toml::table* m_table;
  std::string m_path;
  toml::table* m_resolved;
  std::vector<KeyDoc>* m_docs;
  toml::source_region m_where;
  std::shared_ptr<std::set<std::string>> m_known;
};

}  // namespace control
