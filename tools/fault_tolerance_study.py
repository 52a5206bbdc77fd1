#!/usr/bin/env python3
"""How many random rotor failures an n-assembly survives: the fraction of k-failure sets that keep hover feasible, and with margin.

    python3 tools/fault_tolerance_study.py FTASIM [--out PNG] [--levels 1 2 3] [--sets N] [--level3-sets N] [--seed S] [--dpi N]

FTASIM is the ftasim binary (build/ftasim after `make`). For each level and each k from 1 to the
rotor count (in steps, up to where no set survives), the script draws N distinct k-failure
sets (default 200; at level 3 --level3-sets, default 50: its exact margin costs about 1.5 s a
set) uniformly at random and asks `FTASIM analyze hover --level L --failed ...
--json` whether each can hover (the LP of PHYSICS.md section 6 with w_min = 0) and its control
margin (the available control authority index, exact for levels up to 3). It prints, per level
and k, the fraction feasible and the fraction whose margin is above a quarter of the healthy
assembly's (the issue's threshold for "keeps hovering after detection"), and draws both against
k / rotors in PNG (default docs/img/fault_tolerance_levels.png).

The sets are drawn by numpy's PCG64 generator seeded with --seed (default 1): the same seed
gives the same sets, the same figure and the same table. Needs numpy and matplotlib only
(Debian: python3-numpy python3-matplotlib). Problems are reported as one line on stderr, with
exit status 2.
"""

import argparse
import os
import sys

PROG = "fault_tolerance_study.py"
EXIT_USAGE = 2


def fail(message):
    print(f"{PROG}: {message}", file=sys.stderr)
    sys.exit(EXIT_USAGE)


sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from system_python import ftasim_json, require_numpy_and_matplotlib, save_figure  # noqa: E402

require_numpy_and_matplotlib(fail, "FTASIM_STUDY_REEXEC")
import numpy as np  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

MARGIN_SHARE = 0.25  # of the healthy assembly's margin


def analyze(ftasim, level, failed):
    args = ["analyze", "hover", "--level", level]
    if failed:
        args += ["--failed", ",".join(str(int(j)) for j in failed)]
    return ftasim_json(ftasim, args, fail)


def study(ftasim, level, sets, rng):
    healthy = analyze(ftasim, level, [])
    rotors = healthy["rotors"]
    threshold = MARGIN_SHARE * healthy["control_margin"]
    rows = []
    step = max(1, rotors // 16)
    for k in range(1, rotors + 1, step):
        feasible = margin_ok = 0
        for _ in range(sets):
            failed = sorted(rng.choice(rotors, size=k, replace=False))
            a = analyze(ftasim, level, failed)
            feasible += bool(a["feasible"])
            margin_ok += a["control_margin"] > threshold
        rows.append((k, feasible / sets, margin_ok / sets))
        if feasible == 0:
            break
    return rotors, healthy["control_margin"], rows


def main():
    p = argparse.ArgumentParser(prog=PROG, description="fraction of random k-failure sets that keep hover feasible")
    p.add_argument("ftasim")
    p.add_argument("--out", default="docs/img/fault_tolerance_levels.png")
    p.add_argument("--levels", type=int, nargs="+", default=[1, 2, 3])
    p.add_argument("--sets", type=int, default=200)
    p.add_argument("--level3-sets", type=int, default=50)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--dpi", type=int, default=110)
    o = p.parse_args()
    if not os.path.isfile(o.ftasim):
        fail(f"{o.ftasim}: no such file (build it with make)")
    if any(level < 0 or level > 3 for level in o.levels):
        fail("--levels: 0 to 3 (the exact control margin's range)")
    if o.sets < 1 or o.level3_sets < 1:
        fail("--sets and --level3-sets: at least 1")
    rng = np.random.Generator(np.random.PCG64(o.seed))
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    print("| level | rotors | healthy margin | k | feasible | margin > 1/4 healthy |")
    print("|---|---|---|---|---|---|")
    for level in o.levels:
        sets = o.level3_sets if level == 3 else o.sets
        rotors, margin, rows = study(o.ftasim, level, sets, rng)
        for k, f, m in rows:
            print(f"| {level} | {rotors} | {margin:.4f} | {k} | {f:.3f} | {m:.3f} |")
        x = [k / rotors for k, _, _ in rows]
        label = f"level {level} ({rotors} rotors, {sets} sets per k)"
        ax[0].plot(x, [f for _, f, _ in rows], "o-", label=label)
        ax[1].plot(x, [m for _, _, m in rows], "o-", label=label)
    ax[0].set_title("hover feasible (LP, w_min = 0)")
    ax[1].set_title(f"control margin above {MARGIN_SHARE:g} of the healthy one")
    for a in ax:
        a.set_xlabel("failed rotors / rotors (random sets)")
        a.set_ylabel("fraction of the sets drawn")
        a.set_ylim(-0.02, 1.02)
        a.grid(alpha=0.3)
        a.legend()
    fig.suptitle(f"Random rotor failures, seed {o.seed} (ftasim analyze hover)")
    fig.tight_layout()
    save_figure(fig, o.out, o.dpi, fail)
    print(f"wrote {o.out}")


if __name__ == "__main__":
    main()
