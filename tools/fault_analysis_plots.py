#!/usr/bin/env python3
"""The static fault analysis in pictures: the fewest fatal failures and the control margin against level and mass, and which rotors matter most.

    python3 tools/fault_analysis_plots.py FTASIM [--out PNG] [--levels 1 2 3] [--masses 0.6 1 1.6] [--dpi N]

FTASIM is the ftasim binary. For each level and each mass (a multiple of the assembly's own,
--masses) the script asks `FTASIM analyze faults --json` for the minimum number of failures
that makes hover impossible, with the frame-loss-limited rotors and with the paper's identical
rotors (--rotor-max-thrust-N k_T w_max^2: the same rotor without the frame losses), and the
healthy assembly's control margin. Then, at levels 1 and 2, it fails rotors one at a time,
always the one whose loss lowers the margin most (`analyze hover --failed`), down to the first
set that cannot hover, and it ranks the single failures by the margin they leave, marking each
rotor as a module's top or bottom rotor and its module as top, corner or middle. It prints
the tables it draws and writes one PNG of four panels (default docs/img/fault_analysis.png).
Everything is deterministic (no random draws). Needs numpy and matplotlib (Debian:
python3-numpy python3-matplotlib); problems are one line on stderr with exit status 2.
"""

import argparse
import os
import sys

PROG = "fault_analysis_plots.py"


def fail(message):
    print(f"{PROG}: {message}", file=sys.stderr)
    sys.exit(2)


sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import system_python  # noqa: E402
from system_python import require_numpy_and_matplotlib, save_figure  # noqa: E402

require_numpy_and_matplotlib(fail, "FTASIM_FAULT_PLOTS_REEXEC")
import numpy as np  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

def ftasim_json(ftasim, *args):
    return system_python.ftasim_json(ftasim, args, fail)


def margin_of(hover):
    m = hover["control_margin"]
    return m if m is not None else hover["control_margin_lower"]


# Where a rotor sits: its module (the top one, a corner of the base, or between) and its place
# in the module (the top rotor above the module's three bottom ones).
CATEGORIES = [(m, r) for m in ("top", "corner", "middle") for r in ("top", "bottom")]


def module_class(geometry, level):
    """'top', 'corner' or 'middle' per module: by its centre's height and distance from the axis."""
    centres = {}
    for r in geometry:
        centres.setdefault(r["module"], []).append(r["position_m"])
    out = {}
    heights = {m: np.mean([p[2] for p in ps]) for m, ps in centres.items()}
    radii = {m: np.hypot(np.mean([p[0] for p in ps]), np.mean([p[1] for p in ps])) for m, ps in centres.items()}
    top, rmax = max(heights.values()), max(radii.values())
    for m in centres:
        if level > 0 and heights[m] > top - 1e-6:
            out[m] = "top"
        elif radii[m] > rmax - 1e-6 and heights[m] < min(heights.values()) + 1e-6:
            out[m] = "corner"
        else:
            out[m] = "middle"
    return out


def rotor_class(geometry):
    """'top' for the rotor above its module's three others, else 'bottom'."""
    by_module = {}
    for r in geometry:
        by_module.setdefault(r["module"], []).append(r)
    out = {}
    for rs in by_module.values():
        high = max(r["position_m"][2] for r in rs)
        for r in rs:
            out[r["index"]] = "top" if r["position_m"][2] > high - 1e-9 else "bottom"
    return out


def main():
    p = argparse.ArgumentParser(prog=PROG, description="fault analysis figures")
    p.add_argument("ftasim")
    p.add_argument("--out", default="docs/img/fault_analysis.png")
    p.add_argument("--levels", type=int, nargs="+", default=[1, 2, 3])
    p.add_argument("--masses", type=float, nargs="+", default=[0.6, 0.8, 1.0, 1.2, 1.4, 1.6])
    p.add_argument("--dpi", type=int, default=110)
    o = p.parse_args()
    if not os.path.isfile(o.ftasim):
        fail(f"{o.ftasim}: no such file (build it with make)")
    if any(level < 1 or level > 3 for level in o.levels):
        fail("--levels: 1 to 3 (where the minimum is exact)")
    if any(not (m > 0) for m in o.masses):
        fail("--masses: positive multiples of the assembly's own mass")
    fig, ax = plt.subplots(2, 2, figsize=(11.5, 8.5))

    print("| level | rotors | mass kg | rotors model | min fatal | min fatal / rotors | healthy margin |")
    print("|---|---|---|---|---|---|---|")
    for level in o.levels:
        base = ftasim_json(o.ftasim, "analyze", "faults", "--level", level)
        own = base["mass_kg"]
        for model, extra in (("frame losses", []), ("identical", None)):
            fractions, margins = [], []
            for factor in o.masses:
                args = ["analyze", "faults", "--level", level, "--mass-kg", factor * own]
                if extra is None:
                    args += ["--rotor-max-thrust-N", identical_thrust(o.ftasim)]
                r = ftasim_json(o.ftasim, *args)
                fractions.append(r["min_fatal"] / r["rotors"])
                margins.append(r["control_margin_healthy"])
                print(f"| {level} | {r['rotors']} | {factor * own:.2f} | {model} | {r['min_fatal']} | "
                      f"{r['min_fatal'] / r['rotors']:.3f} | {r['control_margin_healthy']:.4f} |")
            style = "o-" if extra is not None else "s--"
            ax[0, 0].plot(o.masses, fractions, style, label=f"level {level}, {model}")
            ax[0, 1].plot(o.masses, margins, style, label=f"level {level}, {model}")
    ax[0, 0].set_title("fewest failures that make hover impossible")
    ax[0, 0].set_ylabel("min fatal / rotors")
    ax[0, 1].set_title("healthy control margin (ACAI)")
    ax[0, 1].set_ylabel("N, N m (mixed)")
    ax[0, 1].set_yscale("log")
    for a in ax[0]:
        a.set_xlabel("mass / the assembly's own")
        a.grid(alpha=0.3)
        a.legend(fontsize=7)

    # Worst-first failure paths and single-failure ranks, levels 1 and 2.
    print()
    print("| level | failures | worst next rotor | margin after |")
    print("|---|---|---|---|")
    for level in [lv for lv in (1, 2) if lv in o.levels]:
        faults = ftasim_json(o.ftasim, "analyze", "faults", "--level", level)
        geometry = faults["rotors_geometry"]
        n = faults["rotors"]
        failed, path = [], [faults["control_margin_healthy"]]
        singles = None
        while True:
            best = None
            for j in range(n):
                if j in failed:
                    continue
                h = ftasim_json(o.ftasim, "analyze", "hover", "--level", level, "--failed", ",".join(map(str, failed + [j])))
                value = margin_of(h)
                if not failed:
                    singles = singles or {}
                    singles[j] = value
                if best is None or value < best[1]:
                    best = (j, value, h["feasible"])
            failed.append(best[0])
            path.append(best[1])
            print(f"| {level} | {len(failed)} | {best[0]} | {best[1]:.4f} |")
            if not best[2]:
                break
        ax[1, 0].plot(range(len(path)), path, "o-", label=f"level {level} ({n} rotors)")
        rc, mc = rotor_class(geometry), module_class(geometry, level)
        order = sorted(singles, key=lambda j: singles[j])
        # One column per kind of rotor (its module's place, its place in the module), the
        # levels side by side: the margin each single failure leaves, as a share of the healthy.
        shift = -0.15 if level == 1 else 0.15
        for j in range(n):
            kind = CATEGORIES.index((mc[geometry[j]["module"]], rc[j]))
            ax[1, 1].scatter(kind + shift, singles[j] / faults["control_margin_healthy"], s=18,
                             c="tab:blue" if level == 1 else "tab:orange", alpha=0.6)
        for kind, (module, rotor) in enumerate(CATEGORIES):
            values = [singles[j] / faults["control_margin_healthy"] for j in range(n)
                      if (mc[geometry[j]["module"]], rc[j]) == (module, rotor)]
            if values:
                print(f"level {level}: {rotor} rotor of a {module} module: {len(values)} rotors, margin left "
                      f"{min(values):.4f} to {max(values):.4f} of the healthy")
        print(f"level {level}: single failure leaving the least margin: rotor {order[0]} "
              f"({rc[order[0]]} rotor of a {mc[geometry[order[0]]['module']]} module), "
              f"the most: rotor {order[-1]} ({rc[order[-1]]} rotor of a {mc[geometry[order[-1]]['module']]} module)")
        ax[1, 1].scatter([], [], c="tab:blue" if level == 1 else "tab:orange", label=f"level {level}")
    ax[1, 0].axhline(0, color="k", lw=0.8)
    ax[1, 0].set_title("margin as the worst rotor fails, one after another")
    ax[1, 0].set_xlabel("failed rotors")
    ax[1, 0].set_ylabel("control margin")
    ax[1, 0].grid(alpha=0.3)
    ax[1, 0].legend(fontsize=8)
    ax[1, 1].set_xticks(range(len(CATEGORIES)))
    ax[1, 1].set_xticklabels([f"{m} module\n{r} rotor" for m, r in CATEGORIES], fontsize=7)
    ax[1, 1].set_title("one rotor failed: the margin it leaves, by where the rotor sits")
    ax[1, 1].set_ylabel("margin / healthy margin")
    ax[1, 1].grid(alpha=0.3)
    ax[1, 1].legend(fontsize=8)
    fig.suptitle("Static fault analysis (ftasim analyze faults / hover; PHYSICS.md section 6, w_min = 0)")
    fig.tight_layout()
    save_figure(fig, o.out, o.dpi, fail)
    print(f"wrote {o.out}")


_identical = None


def identical_thrust(ftasim):
    """The rotor's thrust at w_max without frame losses, k_T w_max^2: each rotor's bound
    max_thrust_N = eta_j k_T w_max^2 over its efficiency eta_j (analyze faults' rotors_geometry)."""
    global _identical
    if _identical is None:
        g = ftasim_json(ftasim, "analyze", "faults", "--level", 0)["rotors_geometry"]
        _identical = max(r["max_thrust_N"] / r["efficiency"] for r in g)
    return _identical


if __name__ == "__main__":
    main()
