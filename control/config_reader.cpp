#include "control/config_reader.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace control {

namespace {

std::string num_text(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

std::string type_of(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "string";
    case toml::node_type::integer:
      return "integer";
    case toml::node_type::floating_point:
      return "float";
    case toml::node_type::boolean:
      return "boolean";
    case toml::node_type::array:
      return "array";
    case toml::node_type::table:
      return "table";
    default:
      return "date/time";
  }
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

std::string array_text(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num_text(v[i]);
  return s + "]";
}

toml::array to_array(const std::vector<double>& v) {
  toml::array a;
  for (double x : v) a.push_back(x);
  return a;
}

}  // namespace

ConfigError::ConfigError(std::string key_path, toml::source_region where, std::string problem,
                         std::string allowed)
    : std::runtime_error(key_path + ": " + problem +
                         (allowed.empty() ? "" : "; allowed: " + allowed)),
      m_key(std::move(key_path)),
      m_where(std::move(where)),
      m_problem(std::move(problem)),
      m_allowed(std::move(allowed)) {}

bool Interval::contains(double v) const {
  if (std::isnan(v)) return false;
  if (std::isinf(v)) return allow_inf;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Interval::str() const {
  std::string s;
  const bool lo_inf = std::isinf(lo), hi_inf = std::isinf(hi);
  if (lo_inf && hi_inf)
    s = "any finite number";
  else if (hi_inf)
    s = std::string(lo_open ? "> " : ">= ") + num_text(lo);
  else if (lo_inf)
    s = std::string(hi_open ? "< " : "<= ") + num_text(hi);
  else
    s = std::string(lo_open ? "(" : "[") + num_text(lo) + ", " + num_text(hi) +
        (hi_open ? ")" : "]");
  if (allow_inf) s += " or +-inf (no limit)";
  return s;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] =
          std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

Reader::Reader(const toml::table* table, std::string path, toml::table* resolved,
               std::vector<KeyDoc>* docs, toml::source_region where)
    : m_table(table),
      m_path(std::move(path)),
      m_resolved(resolved),
      m_docs(docs),
      m_where(table ? table->source() : where),
      m_known(std::make_shared<std::set<std::string>>()) {}

const toml::node* Reader::node(std::string_view key) const {
  return m_table ? m_table->get(key) : nullptr;
}

bool Reader::has(std::string_view key) const {
  return node(key) != nullptr;
}

std::string Reader::key_path(std::string_view key) const {
  return m_path.empty() ? std::string(key) : m_path + "." + std::string(key);
}

toml::source_region Reader::where(std::string_view key) const {
  const toml::node* n = node(key);
  return n ? n->source() : m_where;
}

void Reader::fail(std::string_view key, const std::string& problem,
                  const std::string& allowed) const {
  throw ConfigError(key_path(key), where(key), problem, allowed);
}

void Reader::fail_at(std::string_view key, std::size_t index, const std::string& problem,
                     const std::string& allowed) const {
  const toml::node* n = node(key);
  const toml::array* a = n ? n->as_array() : nullptr;
  const toml::node* e = a && index < a->size() ? a->get(index) : nullptr;
  throw ConfigError(key_path(key) + "[" + std::to_string(index) + "]", e ? e->source() : where(key),
                    problem, allowed);
}

void Reader::record(std::string_view key, std::string type, std::string def, std::string allowed,
                    std::string_view doc) {
  m_known->insert(std::string(key));
  if (!m_docs) return;
  const std::string p = key_path(key);
  for (const auto& d : *m_docs)
    if (d.path == p) return;
  m_docs->push_back({p, std::move(type), std::move(def), std::move(allowed), std::string(doc)});
}

double Reader::as_number(std::string_view key, const toml::node& n, Interval range) const {
  double v;
  if (auto i = n.as_integer())
    v = static_cast<double>(i->get());
  else if (auto f = n.as_floating_point())
    v = f->get();
  else
    fail(key, "expected a number, got a " + type_of(n), range.str());
  if (!range.contains(v)) fail(key, "value " + num_text(v) + " is out of range", range.str());
  return v;
}

double Reader::number(std::string_view key, std::optional<double> def, Interval range,
                      std::string_view doc) {
  record(key, "float", def ? num_text(*def) : "", range.str(), doc);
  const toml::node* n = node(key);
  double v;
  if (n)
    v = as_number(key, *n, range);
  else if (def)
    v = *def;
  else
    fail(key, "required key is missing", range.str());
  if (m_resolved) m_resolved->insert_or_assign(key, v);
  return v;
}

long Reader::integer(std::string_view key, std::optional<long> def, Interval range,
                     std::string_view doc) {
  record(key, "integer", def ? std::to_string(*def) : "", range.str(), doc);
  const toml::node* n = node(key);
  long v;
  if (n) {
    auto i = n->as_integer();
    if (!i) fail(key, "expected an integer, got a " + type_of(*n), range.str());
    v = static_cast<long>(i->get());
    if (!range.contains(static_cast<double>(v)))
      fail(key, "value " + std::to_string(v) + " is out of range", range.str());
  } else if (def) {
    v = *def;
  } else {
    fail(key, "required key is missing", range.str());
  }
  if (m_resolved) m_resolved->insert_or_assign(key, static_cast<int64_t>(v));
  return v;
}

bool Reader::boolean(std::string_view key, std::optional<bool> def, std::string_view doc) {
  record(key, "boolean", def ? (*def ? "true" : "false") : "", "true, false", doc);
  const toml::node* n = node(key);
  bool v;
  if (n) {
    auto b = n->as_boolean();
    if (!b) fail(key, "expected a boolean, got a " + type_of(*n), "true, false");
    v = b->get();
  } else if (def) {
    v = *def;
  } else {
    fail(key, "required key is missing", "true, false");
  }
  if (m_resolved) m_resolved->insert_or_assign(key, v);
  return v;
}

std::string Reader::choice(std::string_view key, const std::vector<std::string>& allowed,
                           std::optional<std::string> def, std::string_view doc) {
  const std::string all = join(allowed);
  record(key, "string", def ? "\"" + *def + "\"" : "", all, doc);
  const toml::node* n = node(key);
  std::string v;
  if (n) {
    auto s = n->as_string();
    if (!s) fail(key, "expected a string, got a " + type_of(*n), all);
    v = s->get();
    if (std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
      std::string best;
      std::size_t bd = 3;
      for (const auto& a : allowed)
        if (auto d = edit_distance(v, a); d < bd) bd = d, best = a;
      fail(key,
           "'" + v + "' is not a valid choice" +
               (best.empty() ? "" : " (did you mean '" + best + "'?)"),
           all);
    }
  } else if (def) {
    v = *def;
  } else {
    fail(key, "required key is missing", all);
  }
  if (m_resolved) m_resolved->insert_or_assign(key, v);
  return v;
}

std::vector<double> Reader::numbers(std::string_view key, std::optional<std::vector<double>> def,
                                    Interval range, std::string_view doc,
                                    const std::vector<std::size_t>& sizes, std::size_t min_size) {
  std::string allowed = "array of " + range.str();
  if (!sizes.empty()) {
    allowed += " with length";
    for (std::size_t i = 0; i < sizes.size(); ++i)
      allowed += (i ? " or " : " ") + std::to_string(sizes[i]);
  } else if (min_size > 0) {
    allowed += " with length >= " + std::to_string(min_size);
  }
  record(key, "array of float", def ? array_text(*def) : "", allowed, doc);
  const toml::node* n = node(key);
  std::vector<double> v;
  if (n) {
    auto a = n->as_array();
    if (!a) fail(key, "expected an array of numbers, got a " + type_of(*n), allowed);
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& e = *a->get(i);
      if (!e.is_number())
        throw ConfigError(key_path(key) + "[" + std::to_string(i) + "]", e.source(),
                          "expected a number, got a " + type_of(e), allowed);
      const double x = e.is_integer() ? static_cast<double>(e.as_integer()->get())
                                      : e.as_floating_point()->get();
      if (!range.contains(x))
        throw ConfigError(key_path(key) + "[" + std::to_string(i) + "]", e.source(),
                          "value " + num_text(x) + " is out of range", allowed);
      v.push_back(x);
    }
  } else if (def) {
    v = *def;
  } else {
    fail(key, "required key is missing", allowed);
  }
  const bool size_ok = sizes.empty()
                           ? v.size() >= min_size
                           : std::find(sizes.begin(), sizes.end(), v.size()) != sizes.end();
  if (!size_ok) fail(key, "array has " + std::to_string(v.size()) + " entries", allowed);
  if (m_resolved) m_resolved->insert_or_assign(key, to_array(v));
  return v;
}

std::vector<std::vector<double>> Reader::rows(std::string_view key,
                                              std::optional<std::vector<std::vector<double>>> def,
                                              std::size_t cols, std::string_view doc) {
  const std::string allowed = "array of arrays of numbers" +
                              (cols ? " with " + std::to_string(cols) + " entries each" : "");
  std::string dtext;
  if (def) {
    dtext = "[";
    for (std::size_t i = 0; i < def->size(); ++i) dtext += (i ? ", " : "") + array_text((*def)[i]);
    dtext += "]";
  }
  record(key, "array of arrays of float", dtext, allowed, doc);
  const toml::node* n = node(key);
  std::vector<std::vector<double>> v;
  if (n) {
    auto a = n->as_array();
    if (!a) fail(key, "expected an array of arrays, got a " + type_of(*n), allowed);
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& row = *a->get(i);
      const std::string rp = key_path(key) + "[" + std::to_string(i) + "]";
      auto ra = row.as_array();
      if (!ra)
        throw ConfigError(rp, row.source(), "expected an array, got a " + type_of(row), allowed);
      if (cols && ra->size() != cols)
        throw ConfigError(rp, row.source(), "row has " + std::to_string(ra->size()) + " entries",
                          allowed);
      std::vector<double> r;
      for (std::size_t j = 0; j < ra->size(); ++j) {
        const toml::node& e = *ra->get(j);
        if (!e.is_number() || !std::isfinite(e.is_integer() ? 0.0 : e.as_floating_point()->get()))
          throw ConfigError(rp + "[" + std::to_string(j) + "]", e.source(),
                            "expected a finite number", allowed);
        r.push_back(e.is_integer() ? static_cast<double>(e.as_integer()->get())
                                   : e.as_floating_point()->get());
      }
      v.push_back(std::move(r));
    }
  } else if (def) {
    v = *def;
  } else {
    fail(key, "required key is missing", allowed);
  }
  if (m_resolved) {
    toml::array out;
    for (const auto& r : v) out.push_back(to_array(r));
    m_resolved->insert_or_assign(key, std::move(out));
  }
  return v;
}

Reader Reader::sub(std::string_view key, std::string_view doc) {
  record(key, "table", "", "", doc);
  const toml::node* n = node(key);
  const toml::table* t = nullptr;
  if (n) {
    t = n->as_table();
    if (!t) fail(key, "expected a table, got a " + type_of(*n));
  }
  toml::table* res = nullptr;
  if (m_resolved) {
    m_resolved->insert_or_assign(key, toml::table{});
    res = m_resolved->get(key)->as_table();
  }
  return Reader(t, key_path(key), res, m_docs, m_where);
}

void Reader::reject(const std::vector<std::string>& keys, const std::string& because) const {
  for (const auto& k : keys)
    if (has(k)) fail(k, "not used when " + because);
}

void Reader::finish() const {
  if (!m_table) return;
  const std::vector<std::string> known(m_known->begin(), m_known->end());
  for (const auto& [k, n] : *m_table) {
    const std::string key(k.str());
    if (m_known->count(key)) continue;
    std::string best;
    std::size_t bd = std::max<std::size_t>(3, key.size() / 3) + 1;
    for (const auto& c : known)
      if (auto d = edit_distance(key, c); d < bd) bd = d, best = c;
    throw ConfigError(key_path(key), n.source(),
                      "unknown key" + (best.empty() ? "" : " (did you mean '" + best + "'?)"),
                      known.empty() ? "no keys here" : join(known));
  }
}

}  // namespace control
