#!/usr/bin/env python3
"""Closed-loop roll-step responses of n-assemblies, n = 0..3, and how their time constant grows.

    python3 tools/attitude_step_study.py FTASIM [--out PNG] [--levels N] [--keep DIR] [--dpi N]

FTASIM is the ftasim binary (build/ftasim after `make`). For three controllers and each level
n = 0..N (default 3) the script writes a scenario file (one n-assembly in the collapsed
representation, attitude guidance, a 1.5 degree roll step at 0.5 s), runs `FTASIM run FILE
--out DIR`, reads DIR/timeseries.csv and measures the time constant tau: the time after the step
at which the roll first reaches 63.2 % of the step (linear interpolation between records). The
controllers:

    pid        the default cascaded PID (gains per unit inertia: the same loop at every level)
    pid 2^-n   the same PID with attitude_kp, yaw_kp and rate_kp divided by 2^n and rate_ki by
               4^n: the module's attitude loop slowed down by 2^n in time (PHYSICS.md 4's claim)
    lqr        controller.type lqr with its default weights

It prints the table of tau [ms] and tau_n / tau_0 (markdown) and draws PNG (default
docs/img/attitude_step_levels.png): the roll over the step against the time after the step, one
panel per controller and one line per level, with the 63.2 % line and each level's tau marked,
and a fourth panel with tau_n / tau_0 against n. The scenarios and run folders go to a temporary
folder, removed at the end unless --keep names one. docs/control.md quotes the result;
tests/engine/attitude_step_response_test.cpp measures the same in C++ and asserts it.

Needs numpy and matplotlib only (Debian: python3-numpy python3-matplotlib). Problems are
reported as one line on stderr, with exit status 2.
"""

import argparse
import math
import os
import subprocess
import sys
import tempfile

PROG = "attitude_step_study.py"
EXIT_USAGE = 2


def fail(message):
    print(f"{PROG}: {message}", file=sys.stderr)
    sys.exit(EXIT_USAGE)


sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from system_python import require_numpy_and_matplotlib, save_figure  # noqa: E402

require_numpy_and_matplotlib(fail, "FTASIM_STUDY_REEXEC")
import numpy as np  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

STEP_DEG = 1.5      # small signal at every level (2 deg clips the default PID's allocation at level 3)
STEP_AT_S = 0.5
FRACTION = 1.0 - math.exp(-1.0)  # 0.632
# The PID defaults of docs/scenarios.md (controller.pid) that the 2^-n case scales.
PID = {"attitude_kp_per_s": 8.0, "yaw_kp_per_s": 3.0, "rate_kp_per_s": 25.0, "rate_ki_per_s2": 5.0}

# name, label, time after the step to simulate [s] (about 5 tau of the slowest level drawn)
CASES = [
    ("pid", "default PID (gains per unit inertia)", 0.8),
    ("pid_scaled", "PID, attitude gains x 2$^{-n}$, rate_ki x 4$^{-n}$", 6.0),
    ("lqr", "LQR, default weights", 0.8),
]


def pid_gains(case, level):
    if case != "pid_scaled":
        return {}
    slow = 2.0 ** level
    return {"attitude_kp_per_s": PID["attitude_kp_per_s"] / slow, "yaw_kp_per_s": PID["yaw_kp_per_s"] / slow,
            "rate_kp_per_s": PID["rate_kp_per_s"] / slow, "rate_ki_per_s2": PID["rate_ki_per_s2"] / slow ** 2}


def scenario_yaml(case, level, window_s):
    """One n-assembly in attitude guidance, level until STEP_AT_S, then rolled by STEP_DEG."""
    # Every control update (500 Hz) for the fast responses; 250 Hz for the long ones (the replay
    # grows with rate x modules), still 30 records before the fastest of them reaches 63 %.
    # (Not 1000 Hz, the physics rate: `ftasim run` then refuses the step's waypoint event,
    # stamped one physics step before the frame it follows.)
    record_hz = 500 if window_s <= 2.0 else 250
    lines = [
        "format: ftasim/1",
        f"name: attitude_step_{case}_n{level}",
        f"description: roll step of {STEP_DEG} deg at {STEP_AT_S} s, level {level}, {case}",
        "assembly:",
        f"  level: {level}",
        "  representation: collapsed",
        "initial:",
        f"  - level: {level}",
        "    first_module: 0",
        "    position_m: [0, 0, 10]",
        "    guidance: attitude",
        "    waypoints:",
        "      - {t_s: 0, rpy_deg: [0, 0, 0]}",
        f"      - {{t_s: {STEP_AT_S!r}, rpy_deg: [{STEP_DEG!r}, 0, 0]}}",
        "controller:",
        f"  type: {'lqr' if case == 'lqr' else 'pid'}",
    ]
    gains = pid_gains(case, level)
    if gains:
        lines.append("  pid:")
        lines += [f"    {key}: {value!r}" for key, value in gains.items()]
    lines += [
        "sim:",
        f"  duration_s: {STEP_AT_S + window_s!r}",
        f"  record_rate_hz: {record_hz}",
    ]
    return "\n".join(lines) + "\n"


def read_roll(path):
    """(t_s, roll_deg, saturated) of body 0 from a timeseries.csv (long format, docs/outputs.md)."""
    try:
        with open(path, "r", encoding="utf-8") as f:
            columns = [c.strip() for c in f.readline().strip().split(",")]
            data = np.loadtxt(f, delimiter=",", ndmin=2)
    except (OSError, ValueError) as e:
        fail(f"{path}: cannot read it: {e}")
    for c in ("t_s", "body", "roll_deg", "saturated"):
        if c not in columns:
            fail(f"{path}: column {c} is missing")
    col = {c: data[:, i] for i, c in enumerate(columns)}
    mine = col["body"] == 0
    return col["t_s"][mine], col["roll_deg"][mine], col["saturated"][mine]


def time_constant(t, y):
    """First time at which y (the response over the step, from 0 to 1) reaches FRACTION."""
    above = np.nonzero(y >= FRACTION)[0]
    if len(above) == 0 or above[0] == 0:
        return math.nan
    k = above[0]
    return t[k - 1] + (FRACTION - y[k - 1]) / (y[k] - y[k - 1]) * (t[k] - t[k - 1])


def run_case(ftasim, folder, case, level, window_s):
    path = os.path.join(folder, f"{case}_n{level}.yaml")
    out = os.path.join(folder, f"{case}_n{level}")
    with open(path, "w", encoding="utf-8") as f:
        f.write(scenario_yaml(case, level, window_s))
    try:
        done = subprocess.run([ftasim, "run", path, "--out", out], capture_output=True, text=True)
    except OSError as e:
        fail(f"{ftasim}: cannot run it: {e.strerror}")
    if done.returncode != 0:
        message = (done.stderr.strip().splitlines() or [f"exit status {done.returncode}"])[-1]
        fail(f"{ftasim} run {path}: {message}")
    t, roll, saturated = read_roll(os.path.join(out, "timeseries.csv"))
    after = t >= STEP_AT_S - 1e-9
    t_rel = t[after] - STEP_AT_S
    y = roll[after] / STEP_DEG
    return {"t": t_rel, "y": y, "tau": time_constant(t_rel, y), "peak": float(np.max(y)),
            "saturated": bool(np.any(saturated[after] > 0))}


def style():
    plt.rcParams.update({
        "font.size": 9,
        "axes.titlesize": 10,
        "axes.labelsize": 9,
        "legend.fontsize": 8,
        "xtick.labelsize": 8,
        "ytick.labelsize": 8,
        "axes.grid": True,
        "grid.alpha": 0.35,
        "grid.linewidth": 0.6,
        "lines.linewidth": 1.4,
        "savefig.dpi": 150,
        "figure.constrained_layout.use": True,
    })


def draw(results, levels, path, dpi):
    style()
    colours = plt.get_cmap("viridis")(np.linspace(0.0, 0.85, len(levels)))
    fig, axes = plt.subplots(2, 2, figsize=(9.0, 6.4))
    panels = [axes[0, 0], axes[0, 1], axes[1, 0]]
    for ax, (case, label, window_s) in zip(panels, CASES):
        for n, colour in zip(levels, colours):
            r = results[case][n]
            ax.plot(r["t"], r["y"], color=colour,
                    label=f"n = {n} ({4 ** (n + 1)} rotors): $\\tau$ = {1e3 * r['tau']:.0f} ms")
            if not math.isnan(r["tau"]):
                ax.plot([r["tau"]], [FRACTION], "o", color=colour, markersize=4, zorder=3)
        ax.axhline(FRACTION, color="0.3", linewidth=0.8, linestyle=(0, (4, 2)))
        ax.annotate("63.2 %", xy=(1.0, FRACTION), xycoords=("axes fraction", "data"), xytext=(-3, -3),
                    textcoords="offset points", ha="right", va="top", fontsize=7.5, color="0.3")
        ax.set_xlim(0.0, window_s)
        ax.set_ylim(-0.03, 1.12)
        ax.set_title(label)
        ax.set_xlabel("time after the step [s]")
        ax.set_ylabel(f"roll / step ({STEP_DEG:g} deg)")
        ax.legend(loc="lower right", bbox_to_anchor=(1.0, 0.1), frameon=True, framealpha=0.85)
    # The growth law: tau_n / tau_0 against n, with the laws it is compared with.
    ax = axes[1, 1]
    n = np.array(levels, dtype=float)
    for law, text, style_ in ((2.0 ** n, "$2^n$ (the paper's claim)", ":"),
                              (2.0 ** (n / 2), "$\\sqrt{2}^{\\,n}$ (allocated, open loop)", "--"),
                              (np.ones_like(n), "1 (no growth)", "-.")):
        ax.plot(n, law, style_, color="0.55", linewidth=1.0, label=text)
    markers = {"pid": "o", "pid_scaled": "s", "lqr": "^"}
    for (case, label, _), colour in zip(CASES, ("tab:blue", "tab:orange", "tab:green")):
        tau = np.array([results[case][k]["tau"] for k in levels])
        ax.plot(n, tau / tau[0], marker=markers[case], color=colour, label=label.replace(" (gains per unit inertia)", ""))
        ax.annotate(f"{tau[-1] / tau[0]:.2f}", xy=(n[-1], tau[-1] / tau[0]), xytext=(-6, 6 if case != "pid" else -11),
                    textcoords="offset points", ha="right", fontsize=7.5, color=colour)
    ax.set_yscale("log", base=2)
    ax.set_ylim(0.75, 12.0)
    ax.set_xticks(levels)
    ax.set_xlabel("level n")
    ax.set_ylabel("$\\tau_n / \\tau_0$")
    ax.set_title("growth of the time constant")
    ax.legend(loc="upper left", frameon=True, framealpha=0.85)
    fig.suptitle(f"Roll step of {STEP_DEG:g} deg, n-assemblies in attitude guidance (collapsed, ftasim run)",
                 fontsize=10.5)
    folder = os.path.dirname(path) or "."
    os.makedirs(folder, exist_ok=True)
    save_figure(fig, path, dpi, fail)


def table(results, levels):
    head = "| level n | rotors | " + " | ".join(f"{label} tau [ms] | ratio" for _, label, _ in CASES) + " |"
    lines = [head.replace("$^{-n}$", "^-n"), "|" + "---|" * (2 + 2 * len(CASES))]
    for n in levels:
        cells = [str(n), str(4 ** (n + 1))]
        for case, _, _ in CASES:
            r, r0 = results[case][n], results[case][levels[0]]
            cells += [f"{1e3 * r['tau']:.1f}", f"{r['tau'] / r0['tau']:.3f}"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv):
    parser = argparse.ArgumentParser(prog=PROG, description="Roll-step time constants of n-assemblies, n = 0..N.")
    parser.add_argument("ftasim", help="the ftasim binary")
    here = os.path.dirname(os.path.abspath(__file__))
    parser.add_argument("--out", default=os.path.join(here, "..", "docs", "img", "attitude_step_levels.png"),
                        help="the PNG to write (default: docs/img/attitude_step_levels.png)")
    parser.add_argument("--levels", type=int, default=3, help="levels 0..N (default 3)")
    parser.add_argument("--keep", help="keep the scenarios and run folders in this folder")
    parser.add_argument("--dpi", type=int, default=150)
    args = parser.parse_args(argv)
    if not 0 <= args.levels <= 4:
        fail(f"--levels: expected 0..4, got {args.levels}")
    ftasim = os.path.abspath(args.ftasim)
    if not os.access(ftasim, os.X_OK):
        fail(f"{args.ftasim}: not an executable")
    levels = list(range(args.levels + 1))

    def study(folder):
        results = {}
        for case, _, window_s in CASES:
            results[case] = {}
            for n in levels:
                r = results[case][n] = run_case(ftasim, folder, case, n, window_s)
                note = "  SATURATED" if r["saturated"] else ""
                print(f"{case:11s} n={n}: tau {1e3 * r['tau']:7.1f} ms, peak {r['peak']:.3f}{note}", file=sys.stderr)
        return results

    if args.keep:
        os.makedirs(args.keep, exist_ok=True)
        results = study(args.keep)
    else:
        with tempfile.TemporaryDirectory(prefix="attitude_step_") as folder:
            results = study(folder)
    draw(results, levels, os.path.abspath(args.out), args.dpi)
    print(table(results, levels))
    print(f"wrote {os.path.relpath(os.path.abspath(args.out))}", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1:])
