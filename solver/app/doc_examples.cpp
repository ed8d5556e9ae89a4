// Configurations that together visit every branch of every section parser, so that
// `bleedfoil config-doc` records every key. Add a snippet when a parser gains a branch.
#include "solver/app/case.hpp"
#include "solver/app/commands.hpp"

namespace app {

namespace {

// Flow cases (bleedfoil check / mesh / run).
const char* const k_flow_examples[] = {
    // Steady, flat plate: wall, symmetry, inflow, outflow, farfield.
    R"([case]
name = "doc-steady"
mode = "steady"
[mesh]
body = "flat_plate"
[flow]
physics = "rans_sa"
mach = 0.2
reynolds = 5e6
[bc.wall]
type = "wall"
[bc.symmetry]
type = "symmetry"
[bc.inflow]
type = "inflow"
total_pressure_ratio = 1.02828
total_temperature_ratio = 1.008
[bc.outflow]
type = "outflow"
pressure_ratio = 1.0
[bc.farfield]
type = "farfield"
[steady]
[forces]
[output]
)",
    // Unsteady, manufactured-solution rectangle: dirichlet.
    R"([case]
name = "doc-unsteady"
mode = "unsteady"
[mesh]
body = "rectangle"
[mesh.structured]
[flow]
physics = "laminar"
mach = 0.2
reynolds = 100
[bc.left]
type = "dirichlet"
[bc.right]
type = "dirichlet"
[bc.bottom]
type = "dirichlet"
[bc.top]
type = "dirichlet"
[time]
scheme = "bdf2"
[time.newton]
[motion]
type = "analytic_wave"
)",
    // Body-fitted mesh with the bleed channel.
    R"([case]
name = "doc-channel"
mode = "steady"
[mesh]
body = "naca"
[mesh.channel]
enabled = true
[flow]
physics = "euler"
mach = 0.2
reynolds = 1e5
[bc.wall]
type = "wall"
[bc.channel_fore]
type = "wall"
[bc.channel_aft]
type = "wall"
[bc.farfield]
type = "farfield"
)",
};

// Standalone controller cases (bleedfoil control): every plant type and forgetting rule.
// Unsteady bleed-channel cases with the plunge actuator and a controller: [case] name, one head
// (the rest of [case] and the other sections), then the [control] (+ [setpoint], [initial])
// variants.
const char* const k_loop_head = R"(mode = "unsteady"
[mesh]
body = "naca"
[flow]
physics = "rans_sa"
mach = 0.2
reynolds = 1e5
[bc.wall]
type = "wall"
[bc.channel_fore]
type = "wall"
[bc.channel_aft]
type = "wall"
[bc.farfield]
type = "farfield"
[time]
scheme = "bdf2"
[motion]
type = "blended_plunge"
centre = [0.1, 0.02]
direction = [0.0, 1.0]
)";
const char* const k_loop_tails[] = {
    R"([control]
type = "pcaci"
[setpoint]
kind = "constant"
reference = "initial"
value = -0.01
[initial]
)",
    R"([control]
type = "pi"
kp = -1.0
[setpoint]
kind = "steps"
reference = "absolute"
times = [0.0, 10.0]
values = [17.2, 17.19]
)",
    R"([control]
type = "schedule"
u_min = 0.0
u_max = 0.5
schedule = [[0.6, 0.25]]
)",
};

const char* const k_control_examples[] = {
    R"([plant]
type = "tf"
num = [0.0, 1.0, -0.4]
den = [1.0, 0.5, -0.1]
[control]
type = "pcac"
forgetting = "vrf"
[loop]
steps = 10
setpoint = [[0, 1.0]]
)",
    R"([plant]
type = "fopdt"
gain = -0.02
time_constant = 2.0
sample_period = 0.06
[control]
type = "pcaci"
sample_period = 0.06
forgetting = "constant"
[loop]
steps = 10
setpoint = [[0, 1.0]]
)",
    R"([plant]
type = "ss"
a = [[0.5]]
b = [[1.0]]
c = [[1.0]]
[control]
type = "pi"
kp = -1.0
ki = -0.1
forgetting = "none"
[loop]
steps = 10
setpoint = [[0, 1.0]]
)",
};

}  // namespace

std::vector<core::KeyDoc> collect_key_docs() {
  core::KeyRegistry::global().clear();
  for (const char* text : k_flow_examples) parse_case(core::Config::parse(text, "doc-example"));
  int n = 0;
  for (const char* tail : k_loop_tails)
    parse_case(core::Config::parse(
        "[case]\nname = \"doc-loop-" + std::to_string(n++) + "\"\n" + k_loop_head + tail,
        "doc-example"));
  for (const char* text : k_control_examples) {
    core::Config cfg = core::Config::parse(text, "doc-example");
    parse_control_case(cfg);
  }
  return core::KeyRegistry::global().all();
}

}  // namespace app
