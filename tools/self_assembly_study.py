#!/usr/bin/env python3
"""Self-assembly over many seeds: success, flown and predicted assembly times, planning time.

Flies a self-assembly scenario (default scenarios/self_assembly_level2.yaml, whose `scatter`
draws another field for every seed) once per seed with `ftasim run --seed N`, and reads each
run's plan.json (the predicted time) and summary.json (assembled, status, assembly_time_s: the
merge that completes the target, collisions, retries). Prints the success rate, the median and worst flown assembly
time, the prediction's error, and writes a figure: the flown times' histogram and flown
against predicted.

Usage: tools/self_assembly_study.py [--ftasim build/ftasim] [--scenario FILE] [--seeds 50]
                                    [--first-seed 1] [--out docs/img/self_assembly_level2.png] [--json]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time



def fail(message):
    print(f"self_assembly_study.py: {message}", file=sys.stderr)
    sys.exit(2)


sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from system_python import require_numpy_and_matplotlib, save_figure  # noqa: E402

require_numpy_and_matplotlib(fail, "FTASIM_SELF_ASSEMBLY_REEXEC")
import matplotlib.pyplot as plt  # noqa: E402


def one_run(ftasim, scenario, seed, work):
    out = os.path.join(work, f"seed{seed}")
    start = time.perf_counter()
    r = subprocess.run([ftasim, "run", scenario, "--seed", str(seed), "--out", out], capture_output=True, text=True)
    wall = time.perf_counter() - start
    row = {"seed": seed, "exit": r.returncode, "wall_s": wall}
    if r.returncode != 0:
        row["why"] = r.stderr.strip()
        return row
    with open(os.path.join(out, "plan.json")) as f:
        plan = json.load(f)
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    row.update({"status": summary["status"], "assembled": summary["assembled"],
                "predicted_s": plan["predicted_assembly_time_s"], "flown_s": summary["assembly_time_s"],
                "captures_failed": summary["captures_failed"], "collisions": summary["collisions"],
                "retries": summary["retries"], "spares_used": summary["spares_used"]})
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ftasim", default="build/ftasim")
    ap.add_argument("--scenario", default="scenarios/self_assembly_level2.yaml")
    ap.add_argument("--seeds", type=int, default=50)
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--out", default="docs/img/self_assembly_level2.png")
    ap.add_argument("--json", action="store_true", help="print every run's row as JSON too")
    a = ap.parse_args()
    if a.seeds < 1:
        fail("--seeds: at least 1")
    if not os.access(a.ftasim, os.X_OK):
        fail(f"--ftasim {a.ftasim}: not an executable (build first: make build)")
    with tempfile.TemporaryDirectory() as work:
        rows = [one_run(a.ftasim, a.scenario, s, work) for s in range(a.first_seed, a.first_seed + a.seeds)]
    # Success: assembled, ended ok, and no collision on the way.
    ok = [r for r in rows if r.get("assembled") and r.get("status") == "ok" and r.get("flown_s") is not None
          and r.get("collisions") == 0]
    print(f"{a.scenario}: {len(ok)} of {len(rows)} seeds assembled ({100.0 * len(ok) / len(rows):.0f} %)")
    if ok:
        flown = [r["flown_s"] for r in ok]
        err = [abs(r["flown_s"] - r["predicted_s"]) / r["predicted_s"] for r in ok]
        print(f"flown assembly time: median {statistics.median(flown):.2f} s, worst {max(flown):.2f} s, best {min(flown):.2f} s")
        print(f"prediction error: median {100 * statistics.median(err):.1f} %, worst {100 * max(err):.1f} %")
        print(f"wall time per run (plan and flight): median {statistics.median(r['wall_s'] for r in rows):.2f} s")
    print(f"collisions {sum(r.get('collisions', 0) for r in rows)}, retries {sum(r.get('retries', 0) for r in rows)}, "
          f"spares used {sum(r.get('spares_used', 0) for r in rows)}")
    for r in rows:
        if r not in ok:
            print(f"seed {r['seed']}: {r.get('why') or r.get('status')}, {r.get('collisions')} collisions")
    if a.json:
        print(json.dumps(rows))
    if ok and a.out:
        fig, (h, s) = plt.subplots(1, 2, figsize=(10, 4))
        h.hist(flown, bins=15, color="#4477aa")
        h.set_xlabel("flown assembly time (s)")
        h.set_ylabel("seeds")
        h.set_title(f"{len(ok)} of {len(rows)} fields assembled")
        pred = [r["predicted_s"] for r in ok]
        s.scatter(pred, flown, s=12, color="#cc6677")
        lo, hi = min(pred + flown), max(pred + flown)
        s.plot([lo, hi], [lo, hi], color="grey", lw=0.8)
        s.set_xlabel("predicted (s)")
        s.set_ylabel("flown (s)")
        s.set_title("flown against the plan's prediction")
        fig.tight_layout()
        save_figure(fig, a.out, 120, fail)
        print(f"figure: {a.out}")
    return 0 if len(ok) == len(rows) else 1


if __name__ == "__main__":
    sys.exit(main())
