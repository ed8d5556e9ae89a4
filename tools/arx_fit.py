#!/usr/bin/python3
"""Fit a sampled linear model of the actuator to open-loop steps; write a `bleedfoil control` case.

usage: tools/arx_fit.py STEP_DIR BASE_DIR [--order N] [--t-max T] [--control CASE.toml]
                        [--offset Y0] [--change DR] [--samples K] [--sine F AMP] [--out FILE]

STEP_DIR, BASE_DIR: as for tools/plant_step.py (a schedule run and the same start with the
channel left open, on the same time axis). The sensor difference dy = y_step - y_base and the
input u, both taken at the controller samples (multiples of the sample period 0.06) up to
--t-max, are fitted by least squares with the ARX model
    dy_k + a_1 dy_{k-1} + ... + a_N dy_{k-N} = b_0 u_k + b_1 u_{k-1} + ... + b_N u_{k-N}
(u_k is the input reached at t_k, so b_0 carries what the ramp into t_k already did). Prints
the coefficients, the steady gain, the poles and the rms misfit of the free simulation.

--control: a bleedfoil case whose [control] table is copied into a `bleedfoil control` case
(--out, default arx.toml) with the fitted model as a `tf` plant, output offset --offset (the
sensor at the start of control), a constant setpoint offset + --change, --samples samples; with
--sine F AMP an output disturbance AMP sin(2 pi F t) is added (as one step per sample), to see
how the loop passes the flow's own oscillation. Run it with `bleedfoil control FILE`.
"""
import argparse
import sys
import tomllib
from pathlib import Path

import numpy as np

from plant_step import read  # history.csv as float columns


def fit(u, y, n):
    rows, rhs = [], []
    for i in range(n, len(y)):
        rows.append(np.r_[-y[i - n:i][::-1], u[i - n:i + 1][::-1]])
        rhs.append(y[i])
    th, *_ = np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)
    return np.r_[1.0, th[:n]], th[n:]


def simulate(den, num, u):
    n = len(den) - 1
    y = np.zeros_like(u)
    for i in range(n, len(u)):
        y[i] = -den[1:] @ y[i - n:i][::-1] + num @ u[i - n:i + 1][::-1]
    return y


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return repr(v)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("step_dir")
    ap.add_argument("base_dir")
    ap.add_argument("--order", type=int, default=3)
    ap.add_argument("--t-max", type=float, default=10.14, help="fit the samples up to this time")
    ap.add_argument("--sample", type=float, default=0.06)
    ap.add_argument("--control", default=None)
    ap.add_argument("--offset", type=float, default=17.6466)
    ap.add_argument("--change", type=float, default=-0.064)
    ap.add_argument("--samples", type=int, default=667)
    ap.add_argument("--sine", type=float, nargs=2, metavar=("F", "AMP"), default=None)
    ap.add_argument("--out", default="arx.toml")
    a = ap.parse_args()
    if a.order < 1:
        print("--order: at least 1", file=sys.stderr)
        return 2
    s, b = read(Path(a.step_dir) / "history.csv"), read(Path(a.base_dir) / "history.csv")
    t = s["Cur_Time"]
    dy = s["p[sensor]"] - np.interp(t, b["Cur_Time"], b["p[sensor]"])
    k = t / a.sample
    m = (np.abs(k - np.round(k)) < 1e-6) & (t <= a.t_max + 1e-9)
    u, y = s["u"][m], dy[m]
    if len(y) < 4 * (a.order + 1):
        print(f"{a.step_dir}: only {len(y)} samples up to t = {a.t_max}", file=sys.stderr)
        return 2
    den, num = fit(u, y, a.order)
    ys = simulate(den, num, u)
    print(f"ARX order {a.order} from {len(y)} samples (t <= {a.t_max:g}):")
    print(f"  den = {np.round(den, 4).tolist()}")
    print(f"  num = {np.round(num, 4).tolist()}")
    print(f"  steady gain {num.sum() / den.sum():+.4f} per unit u; poles "
          f"{np.round(np.roots(den), 3).tolist()}; free-simulation rms misfit "
          f"{np.sqrt(np.mean((ys - y) ** 2)):.2e}")
    if not a.control:
        return 0
    with open(a.control, "rb") as f:
        case = tomllib.load(f)
    if "control" not in case:
        print(f"{a.control}: no [control] table", file=sys.stderr)
        return 2
    lines = ["# Written by tools/arx_fit.py from " + a.step_dir + " (ARX order "
             f"{a.order}) and the [control] table of {a.control}.", "[plant]", 'type = "tf"',
             f"num = {toml_value([round(x, 6) for x in num.tolist()])}",
             f"den = {toml_value([round(x, 6) for x in den.tolist()])}",
             f"output_offset = {a.offset!r}"]
    if a.sine:
        f_, amp = a.sine
        d = amp * np.sin(2 * np.pi * f_ * a.sample * np.arange(a.samples))
        steps = np.diff(np.r_[0.0, d])
        lines.append("disturbances = [" + ", ".join(f"[{i}, {x:.6e}]" for i, x in
                                                   enumerate(steps)) + "]")
    lines += ["", "[control]"]
    lines += [f"{key} = {toml_value(v)}" for key, v in case["control"].items()]
    lines += ["", "[loop]", f"steps = {a.samples}",
              f"setpoint = [[0, {a.offset + a.change!r}]]", ""]
    Path(a.out).write_text("\n".join(lines))
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
