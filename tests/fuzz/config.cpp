// Fuzz harness: the case loader (issue 7). Input = the text of a case file; every line that
// starts with "#set " (a TOML comment) also gives a `--set` override, the rest of the line,
// applied in order after the file as `bleedfoil check --set` would.
//
// Runs what `bleedfoil check` runs, nothing more: core::Config::parse, Config::set_override, then
// app::parse_case, which lets every module parse its section ([case], [mesh], [flow],
// [numerics], [bc.<tag>], [steady] or [time] + [motion] + [control], [forces], [output]) and
// derives the mesh's boundary tags (it reads an imported mesh file and builds structured meshes
// with one cell per count; body-fitted meshes are not generated). The config is named as if it
// sat in tests/data/, so `mesh.file` can name the small meshes there.
//
// Contract checked: the only exception is core::ConfigError (every invalid input is reported as
// "FILE:LINE:COL: key: problem"); on success the resolved configuration printed as TOML (what
// `check` prints, and what a checkpoint stores) is itself a valid case that resolves to the same
// text. Anything else aborts, which libFuzzer records as a crash.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "solver/app/case.hpp"

namespace {

[[noreturn]] void contract_violation(const std::string& what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_config: %s: %s\n", what.c_str(), detail.c_str());
  std::abort();
}

std::string resolved_text(const app::Case& c) {
  std::ostringstream s;
  s << toml::toml_formatter{c.config.resolved()};
  return s.str();
}

/// The `--set` assignments of the "#set " lines of `text`.
std::vector<std::string> overrides(const std::string& text) {
  static const std::string mark = "#set ";
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    if (text.compare(pos, mark.size(), mark) == 0 && end >= pos + mark.size())
      out.push_back(text.substr(pos + mark.size(), end - pos - mark.size()));
    pos = end + 1;
  }
  return out;
}

const std::string& config_name() {
  static const std::string name = std::string(BLEEDFOIL_SOURCE_DIR) + "/tests/data/fuzz.toml";
  return name;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string resolved;
  try {
    core::Config config = core::Config::parse(text, config_name());
    for (const std::string& o : overrides(text)) config.set_override(o);
    app::Case c = app::parse_case(std::move(config));
    resolved = resolved_text(c);
  } catch (const core::ConfigError&) {
    return 0;
  } catch (const std::exception& e) {
    contract_violation("exception other than core::ConfigError", e.what());
  }
  try {
    const app::Case again = app::parse_case(core::Config::parse(resolved, config_name()));
    if (resolved_text(again) != resolved)
      contract_violation("the resolved configuration does not resolve to itself",
                         "\n--- first\n" + resolved + "\n--- second\n" + resolved_text(again));
  } catch (const std::exception& e) {
    contract_violation("the resolved configuration is not a valid case",
                       std::string(e.what()) + "\n--- resolved\n" + resolved);
  }
  return 0;
}
