// Fuzz harness: the Gmsh reader (issue 7). Input = the text of a .msh file (MSH 2.2 or 4.1).
//
// Contract checked (mesh/gmsh_io.hpp): every error is a std::runtime_error (the reader's
// "FILE:LINE: what is wrong", or Mesh2D::build's BuildError); a mesh that reads is written back
// as MSH 2.2 and read again to the same Mesh2D (same hash). Anything else aborts, which libFuzzer
// records as a crash.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "mesh/gmsh_io.hpp"

namespace {

[[noreturn]] void contract_violation(const std::string& what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_gmsh: %s: %s\n", what.c_str(), detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  mesh::Mesh2D m;
  try {
    m = mesh::read_gmsh_text(text, "fuzz.msh");
  } catch (const std::runtime_error&) {
    return 0;
  } catch (const std::exception& e) {
    contract_violation("exception that is not a std::runtime_error", e.what());
  }
  std::string written;
  try {
    written = mesh::gmsh_text(m);
    const mesh::Mesh2D back = mesh::read_gmsh_text(written, "written.msh");
    if (back.hash() != m.hash())
      contract_violation("write + read changed the mesh (hash differs)", "\n" + written);
  } catch (const std::exception& e) {
    contract_violation("a mesh that read does not read back after writing",
                       std::string(e.what()) + "\n" + written);
  }
  return 0;
}
