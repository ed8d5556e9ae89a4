#include "solver/core/config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace core {

namespace {

std::string type_name(const toml::node& n) {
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

std::string fmt_num(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{}", v);
}

std::string join(const std::vector<std::string>& v, std::string_view sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) s += sep;
    s += v[i];
  }
  return s;
}

std::string quote(const std::string& s) {
  return "\"" + s + "\"";
}

}  // namespace

std::string SourcePos::str() const {
  if (line > 0) return fmt::format("{}:{}:{}", file, line, col);
  return file;
}

ConfigError::ConfigError(const SourcePos& pos, const std::string& key_path,
                         const std::string& problem, const std::string& allowed)
    : std::runtime_error(pos.str() + ": " + (key_path.empty() ? "" : key_path + ": ") + problem +
                         (allowed.empty() ? "" : "; allowed: " + allowed)),
      m_key(key_path) {}

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Range::str() const {
  const bool lo_inf = std::isinf(lo), hi_inf = std::isinf(hi);
  if (lo_inf && hi_inf) return "any finite number";
  if (hi_inf) return fmt::format("{} {}", lo_open ? ">" : ">=", fmt_num(lo));
  if (lo_inf) return fmt::format("{} {}", hi_open ? "<" : "<=", fmt_num(hi));
  return fmt::format("{}{}, {}{}", lo_open ? "(" : "[", fmt_num(lo), fmt_num(hi),
                     hi_open ? ")" : "]");
}

KeyRegistry& KeyRegistry::global() {
  static KeyRegistry r;
  return r;
}

void KeyRegistry::record(const KeyDoc& d) {
  auto it = m_docs.find(d.path);
  if (it == m_docs.end()) {
    m_docs.emplace(d.path, d);
  } else if (it->second.doc.empty()) {
    it->second = d;
  }
}

std::vector<KeyDoc> KeyRegistry::all() const {
  std::vector<KeyDoc> v;
  for (auto& [k, d] : m_docs) v.push_back(d);
  return v;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string nearest(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// Config

Config Config::load(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError({file.string(), 0, 0}, "", "cannot open the configuration file");
  std::stringstream ss;
  ss << in.rdbuf();
  Config c = parse(ss.str(), file.string());
  c.m_file = file;
  return c;
}

Config Config::parse(std::string_view text, const std::string& name) {
  Config c;
  c.m_file = name;
  try {
    c.m_input = std::make_unique<toml::table>(toml::parse(text, std::string_view(name)));
  } catch (const toml::parse_error& e) {
    throw ConfigError(
        {name, static_cast<int>(e.source().begin.line), static_cast<int>(e.source().begin.column)},
        "", fmt::format("malformed TOML: {}", e.description()));
  }
  c.m_resolved = std::make_unique<toml::table>();
  return c;
}

std::filesystem::path Config::base_dir() const {
  auto p = m_file.parent_path();
  return p.empty() ? std::filesystem::path(".") : p;
}

void Config::set_override(const std::string& assignment) {
  const SourcePos where{"--set " + assignment, 0, 0};
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) throw ConfigError(where, "", "expected key.path=value");
  std::string key = assignment.substr(0, eq);
  std::string value = assignment.substr(eq + 1);
  // Split the dotted path.
  std::vector<std::string> parts;
  std::size_t s = 0;
  while (true) {
    auto d = key.find('.', s);
    parts.push_back(key.substr(s, d - s));
    if (d == std::string::npos) break;
    s = d + 1;
  }
  for (auto& p : parts)
    if (p.empty()) throw ConfigError(where, key, "empty component in the key path");
  // Parse the value as TOML; a bare word becomes a string.
  toml::table parsed;
  try {
    parsed = toml::parse(std::string_view("v = " + value), std::string_view("--set"));
  } catch (const toml::parse_error&) {
    parsed = toml::table{};
    parsed.insert("v", value);
  }
  toml::table* t = m_input.get();
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* n = t->get(parts[i]);
    if (!n) {
      t->insert(parts[i], toml::table{});
      n = t->get(parts[i]);
    }
    if (!n->is_table())
      throw ConfigError(where, key,
                        fmt::format("'{}' is a {}, not a table", parts[i], type_name(*n)));
    t = n->as_table();
  }
  if (auto* old = t->get(parts.back()); old && old->is_table())
    throw ConfigError(where, key, "cannot replace a whole table with --set");
  parsed.get("v")->visit([&](auto&& n) { t->insert_or_assign(parts.back(), n); });
  m_overrides[key] = assignment;
}

SourcePos Config::source_of(const std::string& key_path, const toml::node* n) const {
  if (auto it = m_overrides.find(key_path); it != m_overrides.end())
    return {"--set " + it->second, 0, 0};
  if (n && n->source().begin.line > 0)
    return {m_file.string(), static_cast<int>(n->source().begin.line),
            static_cast<int>(n->source().begin.column)};
  return {m_file.string(), 0, 0};
}

Section Config::root() {
  return Section(this, m_input.get(), "", "", m_resolved.get());
}

// ---------------------------------------------------------------------------------------------
// Section

Section::Section(Config* cfg, const toml::table* tbl, std::string path, std::string doc_path,
                 toml::table* resolved)
    : m_cfg(cfg),
      m_table(tbl),
      m_path(std::move(path)),
      m_doc_path(std::move(doc_path)),
      m_resolved(resolved),
      m_known(std::make_shared<std::set<std::string>>()) {}

std::string Section::key_path(std::string_view key) const {
  return m_path.empty() ? std::string(key) : m_path + "." + std::string(key);
}

const toml::node* Section::node(std::string_view key) const {
  return m_table ? m_table->get(key) : nullptr;
}

bool Section::has(std::string_view key) const {
  return node(key) != nullptr;
}

void Section::mark(std::string_view key) {
  m_known->insert(std::string(key));
}

SourcePos Section::pos(std::string_view key) const {
  const toml::node* n = node(key);
  if (n) return m_cfg->source_of(key_path(key), n);
  return m_cfg->source_of(m_path, m_table);
}

void Section::fail(std::string_view key, const std::string& problem,
                   const std::string& allowed) const {
  std::string p = problem;
  if (!node(key) && m_table) {
    // A required key is missing: point at a present key that looks like a misspelling of it.
    std::vector<std::string> present;
    for (auto& [k, n] : *m_table)
      if (!m_known->count(std::string(k.str()))) present.emplace_back(k.str());
    const std::string near = nearest(key, present);
    if (!near.empty()) p += fmt::format(" (is '{}' a misspelling of it?)", near);
  }
  throw ConfigError(pos(key), key_path(key), p, allowed);
}

void Section::record(std::string_view key, std::string type, std::string def, std::string allowed,
                     std::string_view doc) const {
  const std::string p = m_doc_path.empty() ? std::string(key) : m_doc_path + "." + std::string(key);
  KeyRegistry::global().record(
      {p, std::move(type), std::move(def), std::move(allowed), std::string(doc)});
}

double Section::number(std::string_view key, std::optional<double> def, Range range,
                       std::string_view doc) {
  mark(key);
  record(key, "float", def ? fmt_num(*def) : "", range.str(), doc);
  const toml::node* n = node(key);
  double v;
  if (!n) {
    if (!def) fail(key, "required key is missing", range.str());
    v = *def;
  } else if (n->is_floating_point()) {
    v = n->as_floating_point()->get();
  } else if (n->is_integer()) {
    v = static_cast<double>(n->as_integer()->get());
  } else {
    fail(key, fmt::format("expected a number, got a {}", type_name(*n)), range.str());
  }
  if (!range.contains(v))
    fail(key, fmt::format("value {} is out of range", fmt_num(v)), range.str());
  m_resolved->insert_or_assign(key, v);
  return v;
}

long Section::integer(std::string_view key, std::optional<long> def, Range range,
                      std::string_view doc) {
  mark(key);
  record(key, "integer", def ? std::to_string(*def) : "", range.str(), doc);
  const toml::node* n = node(key);
  long v;
  if (!n) {
    if (!def) fail(key, "required key is missing", range.str());
    v = *def;
  } else if (n->is_integer()) {
    v = static_cast<long>(n->as_integer()->get());
  } else {
    fail(key, fmt::format("expected an integer, got a {}", type_name(*n)), range.str());
  }
  if (!range.contains(static_cast<double>(v)))
    fail(key, fmt::format("value {} is out of range", v), range.str());
  m_resolved->insert_or_assign(key, static_cast<int64_t>(v));
  return v;
}

bool Section::boolean(std::string_view key, std::optional<bool> def, std::string_view doc) {
  mark(key);
  record(key, "boolean", def ? (*def ? "true" : "false") : "", "true, false", doc);
  const toml::node* n = node(key);
  bool v;
  if (!n) {
    if (!def) fail(key, "required key is missing", "true, false");
    v = *def;
  } else if (n->is_boolean()) {
    v = n->as_boolean()->get();
  } else {
    fail(key, fmt::format("expected a boolean, got a {}", type_name(*n)), "true, false");
  }
  m_resolved->insert_or_assign(key, v);
  return v;
}

std::string Section::string(std::string_view key, std::optional<std::string> def,
                            std::string_view doc) {
  mark(key);
  record(key, "string", def ? quote(*def) : "", "any string", doc);
  const toml::node* n = node(key);
  std::string v;
  if (!n) {
    if (!def) fail(key, "required key is missing", "a string");
    v = *def;
  } else if (n->is_string()) {
    v = n->as_string()->get();
  } else {
    fail(key, fmt::format("expected a string, got a {}", type_name(*n)), "a string");
  }
  m_resolved->insert_or_assign(key, v);
  return v;
}

std::string Section::choice(std::string_view key, const std::vector<std::string>& allowed,
                            std::optional<std::string> def, std::string_view doc) {
  mark(key);
  const std::string list = join(allowed, ", ");
  record(key, "string", def ? quote(*def) : "", list, doc);
  const toml::node* n = node(key);
  std::string v;
  if (!n) {
    if (!def) fail(key, "required key is missing", list);
    v = *def;
  } else if (n->is_string()) {
    v = n->as_string()->get();
  } else {
    fail(key, fmt::format("expected one of the words below, got a {}", type_name(*n)), list);
  }
  if (std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
    const std::string near = nearest(v, allowed);
    fail(key,
         fmt::format("unknown value \"{}\"{}", v,
                     near.empty() ? "" : " (did you mean \"" + near + "\"?)"),
         list);
  }
  m_resolved->insert_or_assign(key, v);
  return v;
}

std::vector<double> Section::numbers(std::string_view key, std::optional<std::vector<double>> def,
                                     Range range, std::string_view doc, std::size_t exact_size) {
  mark(key);
  std::string d;
  if (def) {
    std::vector<std::string> s;
    for (double x : *def) s.push_back(fmt_num(x));
    d = "[" + join(s, ", ") + "]";
  }
  const std::string allowed =
      (exact_size ? fmt::format("{} numbers, each ", exact_size) : std::string("numbers, each ")) +
      range.str();
  record(key, "array of float", d, allowed, doc);
  const toml::node* n = node(key);
  std::vector<double> v;
  if (!n) {
    if (!def) fail(key, "required key is missing", allowed);
    v = *def;
  } else if (const toml::array* a = n->as_array()) {
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& e = *a->get(i);
      if (e.is_floating_point())
        v.push_back(e.as_floating_point()->get());
      else if (e.is_integer())
        v.push_back(static_cast<double>(e.as_integer()->get()));
      else
        fail(key, fmt::format("element {} is a {}, expected a number", i, type_name(e)), allowed);
    }
  } else {
    fail(key, fmt::format("expected an array of numbers, got a {}", type_name(*n)), allowed);
  }
  if (exact_size && v.size() != exact_size)
    fail(key, fmt::format("has {} elements", v.size()), allowed);
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!range.contains(v[i]))
      fail(key, fmt::format("element {} = {} is out of range", i, fmt_num(v[i])), allowed);
  toml::array out;
  for (double x : v) out.push_back(x);
  m_resolved->insert_or_assign(key, std::move(out));
  return v;
}

std::filesystem::path Section::file(std::string_view key, std::optional<std::string> def,
                                    bool must_exist, std::string_view doc) {
  const bool present = has(key);
  std::string s = string(key, def, doc);
  if (s.empty()) return {};
  std::filesystem::path p(s);
  const bool from_set = present && pos(key).file.starts_with("--set");
  if (p.is_relative() && present && !from_set) p = m_cfg->base_dir() / p;
  if (must_exist && !std::filesystem::exists(p))
    fail(key, fmt::format("file '{}' does not exist", p.string()),
         from_set ? "an existing file (a --set path is relative to the working directory)"
                  : "an existing file (relative to the config file)");
  return p;
}

Section Section::sub(std::string_view key, std::string_view doc, std::string_view doc_name) {
  mark(key);
  const toml::node* n = node(key);
  if (n && !n->is_table()) fail(key, fmt::format("expected a table, got a {}", type_name(*n)));
  const std::string dn = std::string(doc_name.empty() ? key : doc_name);
  const std::string dpath = m_doc_path.empty() ? dn : m_doc_path + "." + dn;
  KeyRegistry::global().record({dpath, "table", "", "", std::string(doc)});
  if (!m_resolved->contains(key)) m_resolved->insert(key, toml::table{});
  toml::table* r = m_resolved->get_as<toml::table>(key);
  return Section(m_cfg, n ? n->as_table() : nullptr, key_path(key), dpath, r);
}

std::vector<std::string> Section::table_keys() {
  std::vector<std::string> v;
  if (!m_table) return v;
  for (auto& [k, n] : *m_table) {
    v.emplace_back(k.str());
  }
  return v;
}

void Section::adopt(std::string_view key, const toml::table& resolved, std::string_view doc) {
  mark(key);
  const std::string dpath =
      m_doc_path.empty() ? std::string(key) : m_doc_path + "." + std::string(key);
  KeyRegistry::global().record({dpath, "table", "", "", std::string(doc)});
  m_resolved->insert_or_assign(key, resolved);
}

void Section::finish() const {
  if (!m_table) return;
  std::vector<std::string> known(m_known->begin(), m_known->end());
  for (auto& [k, n] : *m_table) {
    const std::string key(k.str());
    if (m_known->count(key)) continue;
    const std::string near = nearest(key, known);
    std::string problem = "unknown key";
    if (!near.empty()) problem += fmt::format(" (did you mean '{}'?)", near);
    SourcePos where = m_cfg->source_of(key_path(key), &n);
    if (k.source().begin.line > 0 && where.line > 0) {
      where.line = static_cast<int>(k.source().begin.line);
      where.col = static_cast<int>(k.source().begin.column);
    }
    throw ConfigError(where, key_path(key), problem,
                      known.empty() ? "no keys here" : join(known, ", "));
  }
}

std::string render_config_doc(const std::vector<KeyDoc>& docs) {
  std::string s =
      "# Configuration reference\n\n"
      "Generated by `build/bleedfoil config-doc` from the parsers themselves (a test checks that "
      "this\n"
      "file is current). Keys are lower_snake_case; an unknown key, a wrong type or an "
      "out-of-range\n"
      "value stops the program with `FILE:LINE:COL: key.path: problem; allowed: ...` and exit code "
      "2.\n"
      "A key without a default is required. Any key can be overridden with\n"
      "`--set key.path=value`.\n";
  auto esc = [](const std::string& t) {
    std::string o;
    for (char c : t) o += (c == '|') ? std::string("\\|") : std::string(1, c);
    return o;
  };
  std::map<std::string, std::string> tables{{"", "Top-level keys."}};
  std::map<std::string, std::vector<const KeyDoc*>> keys;
  for (const auto& d : docs) {
    if (d.type == "table") {
      tables[d.path] = d.doc;
      continue;
    }
    const auto dot = d.path.rfind('.');
    keys[dot == std::string::npos ? "" : d.path.substr(0, dot)].push_back(&d);
  }
  for (const auto& [parent, list] : keys)
    if (!tables.count(parent)) tables[parent] = "";
  for (const auto& [t, doc] : tables) {
    auto it = keys.find(t);
    if (it == keys.end()) continue;
    s += fmt::format(
        "\n## {}\n\n{}\n\n| key | type | default | allowed | meaning |\n|---|---|---|---|---|\n",
        t.empty() ? "top level" : "`[" + t + "]`", doc);
    for (const KeyDoc* d : it->second)
      s += fmt::format("| `{}` | {} | {} | {} | {} |\n", d->path, d->type,
                       d->def.empty() ? "**required**" : "`" + esc(d->def) + "`", esc(d->allowed),
                       esc(d->doc));
  }
  return s;
}

}  // namespace core
