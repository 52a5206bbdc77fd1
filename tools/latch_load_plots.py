#!/usr/bin/env python3
"""A run's latch loads over time (outputs.latch_loads), beside the static top case and the members' buckling load.

    python3 tools/latch_load_plots.py FTASIM RUN_DIR [--out PNG] [--dpi N]

RUN_DIR holds a run's latch_loads.csv, timeseries.csv and model.json (`ftasim run` of a scenario
with `outputs.latch_loads: true`). For every record time the script takes the largest latch
force and the largest axial member force of any solved body, and draws them over time with the
body's speed and yaw rate below; beside them the same assembly's static `top` case with the
payload hung at the top vertex (`FTASIM analyze truss --case top --payload-kg P`, P the run's
payloads' sum: the steady hover the flight starts from) and Euler's K = 2 buckling load. It
prints the peaks and the static values and writes one PNG (default RUN_DIR/latch_loads.png).
Deterministic. Needs numpy and matplotlib (Debian: python3-numpy python3-matplotlib); problems
are one line on stderr with exit status 2.
"""

import argparse
import json
import os
import sys

PROG = "latch_load_plots.py"


def fail(message):
    print(f"{PROG}: {message}", file=sys.stderr)
    sys.exit(2)


sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import system_python  # noqa: E402
from system_python import require_numpy_and_matplotlib, save_figure  # noqa: E402

require_numpy_and_matplotlib(fail, "FTASIM_LATCH_PLOTS_REEXEC")
import numpy as np  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

LATCH_COLUMNS = ["t_s", "body", "port", "module_a", "module_b", "fx_N", "fy_N", "fz_N", "axial_max_N"]


def read_csv(path, columns):
    if not os.path.isfile(path):
        fail(f"{path}: not found (run a scenario with outputs.latch_loads: true)")
    with open(path, encoding="utf-8") as f:
        header = f.readline().strip().split(",")
    missing = [c for c in columns if c not in header]
    if missing:
        fail(f"{path}:1: header lacks {', '.join(missing)}")
    try:
        data = np.genfromtxt(path, delimiter=",", names=True, ndmin=1, invalid_raise=True)
    except ValueError as e:
        fail(f"{path}: {e}")
    return data


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("ftasim")
    ap.add_argument("run_dir")
    ap.add_argument("--out")
    ap.add_argument("--dpi", type=int, default=120)
    a = ap.parse_args()
    if not os.access(a.ftasim, os.X_OK):
        fail(f"{a.ftasim}: not an executable (build first: make build)")
    loads = read_csv(os.path.join(a.run_dir, "latch_loads.csv"), LATCH_COLUMNS)
    if loads.size == 0:
        fail(f"{os.path.join(a.run_dir, 'latch_loads.csv')}: no rows (no whole assembly flew free)")
    series = read_csv(os.path.join(a.run_dir, "timeseries.csv"), ["t_s", "body", "vx_m_s", "vy_m_s", "vz_m_s", "r_rad_s"])
    model_path = os.path.join(a.run_dir, "model.json")
    try:
        with open(model_path, encoding="utf-8") as f:
            model = json.load(f)
        level = int(model["level"])
        payload_kg = float(model["payload_kg"])
    except (OSError, ValueError, KeyError, TypeError) as e:
        fail(f"{model_path}: {e}")
    static = system_python.ftasim_json(a.ftasim, ["analyze", "truss", "--level", str(level), "--case", "top",
                                                  "--payload-kg", f"{payload_kg:g}"], fail)
    k2 = static["buckling_load_K2_N"]
    static_member = max(static["max_tension_N"], static["max_compression_N"])

    times = np.unique(loads["t_s"])
    force = np.sqrt(loads["fx_N"] ** 2 + loads["fy_N"] ** 2 + loads["fz_N"] ** 2)
    latch_peak = np.array([force[loads["t_s"] == t].max() for t in times])
    member_peak = np.array([loads["axial_max_N"][loads["t_s"] == t].max() for t in times])
    first = series["body"] == series["body"][0]
    speed = np.sqrt(series["vx_m_s"] ** 2 + series["vy_m_s"] ** 2 + series["vz_m_s"] ** 2)[first]
    print(f"{level}-assembly with {payload_kg:g} kg: static top case {static_member:.2f} N, Euler K = 2 {k2:.1f} N")
    print(f"flight: first record {latch_peak[0]:.2f} N latch, {member_peak[0]:.2f} N member; "
          f"peak {latch_peak.max():.2f} N latch at t = {times[np.argmax(latch_peak)]:g} s, "
          f"{member_peak.max():.2f} N member at t = {times[np.argmax(member_peak)]:g} s "
          f"({member_peak.max() / static_member:.2f} x static, K = 2 margin {k2 / member_peak.max():.2f})")

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 6), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    top.plot(times, member_peak, color="#cc3311", lw=1.6, label="largest member force (any member)")
    top.plot(times, latch_peak, color="#4477aa", lw=1.6, label="largest latch force (any latch)")
    top.axhline(static_member, color="#777777", lw=1.0, ls="--", label=f"static top case, {payload_kg:g} kg: {static_member:.1f} N")
    top.axhline(k2, color="black", lw=0.8, ls=":", label=f"Euler K = 2: {k2:.0f} N")
    top.set_ylabel("force (N)")
    top.set_ylim(0, max(k2, member_peak.max()) * 1.1)
    top.legend(fontsize=8, loc="upper right")
    top.grid(alpha=0.3)
    top.set_title(f"latch and member loads in flight: {level}-assembly, {payload_kg:g} kg at the top vertex")
    bottom.plot(series["t_s"][first], speed, color="#228833", lw=1.4, label="speed (m/s)")
    bottom.plot(series["t_s"][first], series["r_rad_s"][first], color="#aa3377", lw=1.4, label="yaw rate (rad/s)")
    bottom.set_xlabel("time (s)")
    bottom.legend(fontsize=8, loc="upper right")
    bottom.grid(alpha=0.3)
    fig.tight_layout()
    out = a.out or os.path.join(a.run_dir, "latch_loads.png")
    save_figure(fig, out, a.dpi, fail)
    print(f"figure: {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
