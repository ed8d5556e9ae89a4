// bleedfoil: 2D airfoil with a variable-width bleed channel, unsteady RANS-SA on a moving mesh,
// closed loop with PCAC / PCACi / PI.
//
// 1. parse the command line (CLI11 sub-commands);
// 2. hand over to the sub-command, which loads and validates the case, builds what it needs and
//    writes its outputs;
// 3. map errors to exit codes (2: invalid input, the command line included; 3: run failure).
#include <CLI/CLI.hpp>
#include <iostream>

#include "bleedfoil_version.hpp"
#include "solver/app/commands.hpp"
#include "solver/app/threads.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"bleedfoil: bleed-channel airfoil, RANS-SA on a moving mesh, adaptive flow control"};
  cli.set_version_flag("--version", std::string("bleedfoil ") + bleedfoil::git_describe);
  cli.require_subcommand(1);

  app::CommonOptions o;
  std::string restart, doc_out;

  auto* check =
      cli.add_subcommand("check", "Validate a case and print the resolved configuration as TOML");
  check->add_option("case", o.case_file, "Case file (TOML)")->required();
  check->add_option("--set", o.overrides, "Override a key: key.path=value (repeatable)");

  auto* mesh = cli.add_subcommand(
      "mesh", "Build the mesh, print its quality report, write mesh.h5/.xmf/.msh");
  mesh->add_option("case", o.case_file, "Case file (TOML)")->required();
  mesh->add_option("--out", o.out_dir, "Output directory (default: mesh-<case name>)");
  mesh->add_option("--set", o.overrides, "Override a key: key.path=value (repeatable)");

  auto* run = cli.add_subcommand("run", "Run a case");
  run->add_option("case", o.case_file, "Case file (TOML)")->required();
  run->add_option("--out", o.out_dir, "Run directory (default: runs/<case name>)");
  run->add_option("--set", o.overrides, "Override a key: key.path=value (repeatable)");
  run->add_option("--restart", restart, "Continue a run from this checkpoint.h5");
  int threads = 0;
  run->add_option("--threads", threads,
                  "OpenMP threads of the assembly (default: OMP_NUM_THREADS if set, else 1)")
      ->check(CLI::Range(1, 1024));

  auto* control =
      cli.add_subcommand("control", "Close a controller loop around a discrete-time plant");
  control->add_option("case", o.case_file, "Case file (TOML) with [plant] and [control]")
      ->required();
  control->add_option("--out", o.out_dir, "Output directory (default: control-<case name>)");
  control->add_option("--set", o.overrides, "Override a key: key.path=value (repeatable)");

  auto* cdoc =
      cli.add_subcommand("config-doc", "Write the configuration reference (docs/config.md)");
  cdoc->add_option("--out", doc_out, "Output file (default: standard output)");

  auto* lo = cli.add_subcommand("list-outputs", "Print every history column with its meaning");

  try {
    cli.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    cli.exit(e);  // prints the message and the usage hint
    return 2;     // invalid input, like a bad config
  }

  if (*check) return app::cmd_check(o);
  if (*mesh) return app::cmd_mesh(o);
  if (*run) {
    std::cout << app::describe(app::configure_threads(threads)) << "\n";
    return app::cmd_run(o, restart);
  }
  if (*control) return app::cmd_control(o);
  if (*cdoc) return app::cmd_config_doc(doc_out);
  if (*lo) return app::cmd_list_outputs();
  return 1;
}
