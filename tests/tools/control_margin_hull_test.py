#!/usr/bin/env python3
"""The control margin of `ftasim analyze hover` against Qhull: the attainable set's convex hull from its 2^n vertices.

    python3 tests/tools/control_margin_hull_test.py FTASIM

For seeded random failure sets of a 1-assembly leaving 4 to 10 live rotors, the script rebuilds
each live rotor's wrench per newton from `ftasim analyze faults --json`'s rotors_geometry (hub
position, yaw_per_thrust) and `analyze inertia --json`'s centre of mass, takes every subset of
the live rotors at full thrust (the zonotope's 2^n vertices, up to 1024), lets scipy's
ConvexHull (Qhull) find the hull's facets, and compares min over the facets of
(offset - n.G) with `analyze hover --failed ... --json`'s control_margin: equal to 1e-9 N, inside
and outside. Qhull is an independent path: it never sees a generator triple. Exits 1 on a
mismatch, 2 when it cannot run.
"""

import itertools
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import system_python  # noqa: E402
from system_python import require_numpy_and_matplotlib  # noqa: E402


def fail(message):
    print(f"control_margin_hull_test: {message}", file=sys.stderr)
    sys.exit(2)


require_numpy_and_matplotlib(fail, "FTASIM_HULL_REEXEC")
import numpy as np  # noqa: E402

try:
    from scipy.spatial import ConvexHull  # noqa: E402
except ImportError:
    fail("scipy is missing (Debian: python3-scipy, installed by tools/deps.sh)")

G_M_S2 = 9.80665


def ftasim_json(ftasim, *args):
    return system_python.ftasim_json(ftasim, args, fail)


def main():
    if len(sys.argv) != 2:
        fail("usage: control_margin_hull_test.py FTASIM")
    ftasim = sys.argv[1]
    faults = ftasim_json(ftasim, "analyze", "faults", "--level", "1")
    com = np.array(ftasim_json(ftasim, "analyze", "inertia", "--level", "1")["com_m"])
    weight = faults["mass_kg"] * G_M_S2
    G = np.array([weight, 0.0, 0.0, 0.0])
    # Rotor j's wrench per newton of thrust (thrust along body z): (1, y, -x, yaw_per_thrust).
    geometry = faults["rotors_geometry"]
    per_thrust = np.array([[1.0, r["position_m"][1] - com[1], -(r["position_m"][0] - com[0]), r["yaw_per_thrust_m"]]
                           for r in geometry])
    max_thrust = np.array([r["max_thrust_N"] for r in geometry])
    rng = np.random.Generator(np.random.PCG64(5))
    worst, signs = 0.0, set()
    for trial in range(14):
        live_count = 4 + trial % 7
        live = sorted(int(j) for j in rng.choice(len(geometry), size=live_count, replace=False))
        failed = [j for j in range(len(geometry)) if j not in live]
        edges = per_thrust[live] * max_thrust[live][:, None]
        vertices = np.array([edges[list(s)].sum(axis=0) if s else np.zeros(4)
                             for k in range(live_count + 1) for s in itertools.combinations(range(live_count), k)])
        hull = ConvexHull(vertices)
        # Qhull's facets: n.x + offset <= 0 inside, n a unit outward normal.
        by_hull = float(np.min(-(hull.equations[:, :4] @ G + hull.equations[:, 4])))
        hover = ftasim_json(ftasim, "analyze", "hover", "--level", "1", "--failed", ",".join(map(str, failed)))
        by_ftasim = hover["control_margin"]
        diff = abs(by_hull - by_ftasim)
        worst = max(worst, diff)
        signs.add(by_ftasim > 0)
        print(f"{live_count:2d} live rotors {live}: ftasim {by_ftasim:+.12f}, Qhull {by_hull:+.12f}, differ {diff:.1e}")
        if diff > 1e-9:
            print(f"control_margin_hull_test: margin differs by {diff:.3e} N for live rotors {live}", file=sys.stderr)
            sys.exit(1)
    if signs != {True, False}:
        print("control_margin_hull_test: the sets drawn were all inside or all outside", file=sys.stderr)
        sys.exit(1)
    print(f"14 sets, 16 to 1024 vertices: largest difference {worst:.1e} N")


if __name__ == "__main__":
    main()
