#pragma once
/// The named output registry and the history file.
///
/// Every monitored quantity is declared once (key, CSV header, group, description, unit) and
/// feeds the screen line, `history.csv`, the controller's signals and the regression tests,
/// which compare history columns by name. Headers follow SU2 where the quantity is shared
/// ("Time_Iter", "Cur_Time", "CL", "CD", "CMz", "rms[Rho]", ..., "Linear_Solver_Iterations",
/// "Time(sec)"); ours are lower_snake_case.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace app {

struct OutputColumn {
  std::string header;       ///< CSV column name
  std::string group;        ///< e.g. "time", "residual", "forces", "ale", "control", "probes"
  std::string description;  ///< meaning and unit
};

class OutputRegistry {
 public:
  /// Declare a column; returns its index. Throws std::logic_error on a duplicate header.
  int add(const std::string& header, const std::string& group, const std::string& description);
  /// Index of a header, or -1.
  int find(const std::string& header) const;
  void set(int index, double value) { m_values[static_cast<std::size_t>(index)] = value; }
  void set(const std::string& header, double value);
  double get(int index) const { return m_values[static_cast<std::size_t>(index)]; }
  double get(const std::string& header) const;
  const std::vector<OutputColumn>& columns() const { return m_columns; }
  const std::vector<double>& values() const { return m_values; }

 private:
  std::vector<OutputColumn> m_columns;
  std::vector<double> m_values;
  std::map<std::string, int> m_index;
};

/// history.csv: one row per step, every row flushed whole (a crash loses nothing written).
/// On restart the existing file is kept up to the restart time: rows with Cur_Time later than
/// it are dropped (the file is rewritten atomically), then new rows are appended.
class HistoryWriter {
 public:
  /// Create (or, with `restart_time`, continue) `file`. Throws std::runtime_error naming the
  /// file when it cannot be written, or when an existing file's header differs.
  HistoryWriter(const std::filesystem::path& file, const OutputRegistry& reg,
                std::optional<double> restart_time = std::nullopt);
  /// A CSV with a given header line whose rows are formatted by the caller (write_line);
  /// `time_column` names the column compared with the restart time (e.g. control.csv's "t").
  HistoryWriter(const std::filesystem::path& file, const std::string& header,
                const std::string& time_column, std::optional<double> restart_time);
  ~HistoryWriter();
  HistoryWriter(const HistoryWriter&) = delete;
  HistoryWriter& operator=(const HistoryWriter&) = delete;

  /// Append the registry's current values as one row (full precision) and flush.
  void write_row(const OutputRegistry& reg);
  /// Append one preformatted row (without the newline) and flush. Throws std::runtime_error
  /// naming the file when the write fails (disk full, ...) or when the file was deleted or
  /// replaced since it was opened (rows written to it would be lost).
  void write_line(std::string line);

 private:
  std::filesystem::path m_file;
  std::FILE* m_fp = nullptr;
  std::uint64_t m_dev = 0, m_ino = 0;  ///< identity of the open file (deleted/replaced check)
};

/// Reads a CSV written by HistoryWriter: header and rows (tests, restart, regression).
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const;  ///< -1 when absent
};
CsvTable read_csv(const std::filesystem::path& file);

}  // namespace app
