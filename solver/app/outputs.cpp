#include "solver/app/outputs.hpp"

#include <fmt/format.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace app {

int OutputRegistry::add(const std::string& header, const std::string& group,
                        const std::string& description) {
  if (m_index.count(header)) throw std::logic_error("output registry: duplicate column " + header);
  m_index[header] = static_cast<int>(m_columns.size());
  m_columns.push_back({header, group, description});
  m_values.push_back(0.0);
  return static_cast<int>(m_columns.size()) - 1;
}

int OutputRegistry::find(const std::string& header) const {
  auto it = m_index.find(header);
  return it == m_index.end() ? -1 : it->second;
}

void OutputRegistry::set(const std::string& header, double value) {
  const int i = find(header);
  if (i < 0) throw std::logic_error("output registry: no column " + header);
  set(i, value);
}

double OutputRegistry::get(const std::string& header) const {
  const int i = find(header);
  if (i < 0) throw std::logic_error("output registry: no column " + header);
  return get(i);
}

namespace {

std::string header_line(const OutputRegistry& reg) {
  std::string s;
  for (std::size_t i = 0; i < reg.columns().size(); ++i) {
    if (i) s += ',';
    s += '"' + reg.columns()[i].header + '"';
  }
  return s;
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

}  // namespace

HistoryWriter::HistoryWriter(const std::filesystem::path& file, const OutputRegistry& reg,
                             std::optional<double> restart_time)
    : HistoryWriter(file, header_line(reg), "Cur_Time", restart_time) {}

HistoryWriter::HistoryWriter(const std::filesystem::path& file, const std::string& header,
                             const std::string& time_column, std::optional<double> restart_time)
    : m_file(file) {
  if (restart_time && std::filesystem::exists(file)) {
    // Keep the rows up to the restart time, rewrite atomically, then append.
    std::ifstream in(file);
    std::string first, line;
    std::getline(in, first);
    if (first != header)
      throw std::runtime_error(file.string() +
                               ": existing history has different columns; cannot append");
    const auto names = split_csv(first);
    int tcol = -1;
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == time_column) tcol = static_cast<int>(i);
    std::vector<std::string> keep;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      const auto cells = split_csv(line);
      if (static_cast<int>(cells.size()) != static_cast<int>(names.size())) break;  // torn last row
      if (tcol >= 0 &&
          std::stod(cells[tcol]) > *restart_time + 1e-12 * (1.0 + std::abs(*restart_time)))
        break;
      keep.push_back(line);
    }
    const auto tmp = std::filesystem::path(file.string() + ".tmp");
    {
      std::ofstream out(tmp, std::ios::trunc);
      out << header << "\n";
      for (auto& k : keep) out << k << "\n";
      out.flush();
      if (!out) throw std::runtime_error(tmp.string() + ": cannot write");
    }
    std::filesystem::rename(tmp, file);
    m_fp = std::fopen(file.c_str(), "a");
  } else {
    m_fp = std::fopen(file.c_str(), "w");
    if (m_fp) {
      std::fputs((header + "\n").c_str(), m_fp);
      std::fflush(m_fp);
    }
  }
  if (!m_fp)
    throw std::runtime_error(file.string() + ": cannot open for writing: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(::fileno(m_fp), &st) == 0) {
    m_dev = static_cast<std::uint64_t>(st.st_dev);
    m_ino = static_cast<std::uint64_t>(st.st_ino);
  }
}

HistoryWriter::~HistoryWriter() {
  if (m_fp) std::fclose(m_fp);
}

void HistoryWriter::write_row(const OutputRegistry& reg) {
  std::string s;
  s.reserve(reg.values().size() * 24);
  for (std::size_t i = 0; i < reg.values().size(); ++i) {
    if (i) s += ',';
    s += fmt::format("{:.17g}", reg.values()[i]);
  }
  write_line(s);
}

void HistoryWriter::write_line(std::string line) {
  struct stat st {};
  if (::stat(m_file.c_str(), &st) != 0 || static_cast<std::uint64_t>(st.st_ino) != m_ino ||
      static_cast<std::uint64_t>(st.st_dev) != m_dev)
    throw std::runtime_error(m_file.string() +
                             ": deleted or replaced while the run was writing it; stopping (rows "
                             "written from here on would be lost)");
  line += '\n';
  // One write call per row, then flush: a killed process leaves whole rows (or a torn last
  // row, which the restart reader drops).
  if (std::fputs(line.c_str(), m_fp) < 0 || std::fflush(m_fp) != 0)
    throw std::runtime_error(m_file.string() + ": write failed: " + std::strerror(errno));
}

int CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

CsvTable read_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  CsvTable t;
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(file.string() + ": empty file");
  t.header = split_csv(line);
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    const auto cells = split_csv(line);
    if (cells.size() != t.header.size())
      throw std::runtime_error(fmt::format("{}:{}: {} values, expected {}", file.string(), lineno,
                                           cells.size(), t.header.size()));
    std::vector<double> row;
    for (auto& c : cells) row.push_back(std::stod(c));
    t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace app
