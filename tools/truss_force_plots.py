#!/usr/bin/env python3
"""The truss's largest member forces against payload, per load case (PHYSICS.md section 5), beside Euler's buckling loads.

    python3 tools/truss_force_plots.py FTASIM [--level 2] [--max-payload-kg 30] [--step-kg 2] [--out PNG] [--dpi N]

FTASIM is the ftasim binary. For each case (rest, top, corners) and each payload from 0 to
--max-payload-kg the script asks `FTASIM analyze truss --json` for the largest tension and
compression, and draws them against the payload with the buckling loads for K = 1 and K = 2;
hovering payloads the real rotors cannot lift are drawn dashed. It prints the table it draws and
writes one PNG (default docs/img/truss_forces.png). Deterministic. Needs numpy and matplotlib
(Debian: python3-numpy python3-matplotlib); problems are one line on stderr with exit status 2.
"""

import argparse
import os
import sys

PROG = "truss_force_plots.py"


def fail(message):
    print(f"{PROG}: {message}", file=sys.stderr)
    sys.exit(2)


sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import system_python  # noqa: E402
from system_python import require_numpy_and_matplotlib, save_figure  # noqa: E402

require_numpy_and_matplotlib(fail, "FTASIM_TRUSS_PLOTS_REEXEC")
import numpy as np  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

CASES = ("rest", "top", "corners")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("ftasim")
    ap.add_argument("--level", type=int, default=2)
    ap.add_argument("--max-payload-kg", type=float, default=30.0)
    ap.add_argument("--step-kg", type=float, default=2.0)
    ap.add_argument("--out", default="docs/img/truss_forces.png")
    ap.add_argument("--dpi", type=int, default=120)
    a = ap.parse_args()
    if not os.access(a.ftasim, os.X_OK):
        fail(f"{a.ftasim}: not an executable (build first: make build)")
    if not (a.step_kg > 0 and a.max_payload_kg >= 0):
        fail("--step-kg must be positive and --max-payload-kg 0 or more")
    payloads = np.arange(0.0, a.max_payload_kg + 1e-9, a.step_kg)
    rows = {}
    for case in CASES:
        rows[case] = [system_python.ftasim_json(a.ftasim, ["analyze", "truss", "--level", str(a.level), "--case", case,
                                                            "--payload-kg", f"{p:g}"], fail) for p in payloads]
    k1 = rows["rest"][0]["buckling_load_K1_N"]
    k2 = rows["rest"][0]["buckling_load_K2_N"]
    print(f"{a.level}-assembly: Euler buckling load {k1:.1f} N (K = 1), {k2:.1f} N (K = 2)")
    print(f"{'case':<9}{'payload kg':>11}{'tension N':>11}{'compression N':>15}{'hover':>7}")
    for case in CASES:
        for p, r in zip(payloads, rows[case]):
            print(f"{case:<9}{p:>11g}{r['max_tension_N']:>11.2f}{r['max_compression_N']:>15.2f}"
                  f"{'' if case == 'rest' else ('yes' if r['hover_feasible'] else 'no'):>7}")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    colours = {"rest": "#777777", "top": "#4477aa", "corners": "#cc6677"}
    for ax, key, title in ((axes[0], "max_tension_N", "largest tension"), (axes[1], "max_compression_N", "largest compression")):
        for case in CASES:
            values = np.array([r[key] for r in rows[case]])
            can = np.array([case == "rest" or r["hover_feasible"] for r in rows[case]])
            ax.plot(payloads[can], values[can], color=colours[case], lw=1.8, label=case)
            if (~can).any():
                first = np.argmax(~can)
                ax.plot(payloads[max(first - 1, 0):], values[max(first - 1, 0):], color=colours[case], lw=1.2, ls="--")
        ax.axhline(k2, color="black", lw=0.8, ls=":")
        ax.text(payloads[-1], k2, " Euler K = 2", va="bottom", ha="right", fontsize=8)
        ax.set_xlabel("payload (kg)")
        ax.set_title(title)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("member force (N)")
    axes[0].legend(title="case (dashed: rotors cannot hover it)", fontsize=8, title_fontsize=8)
    fig.suptitle(f"{a.level}-assembly as a truss (PHYSICS.md section 5); Euler K = 1: {k1:.0f} N, off the scale")
    fig.tight_layout()
    save_figure(fig, a.out, a.dpi, fail)
    print(f"figure: {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
