#!/usr/bin/env python3
"""ctest scenario_run.<name>: `ftasim run` flies one file of scenarios/ to the end it is meant to have.

    python3 tests/tools/scenario_runs_test.py FTASIM SCENARIO OUT_DIR EXPECTATIONS_JSON

Runs `FTASIM run SCENARIO --out OUT_DIR`, checks that it exits 0 and that OUT_DIR/summary.json
holds what EXPECTATIONS_JSON (tests/tools/scenario_expectations.json) says for that file: its own
entry, else the default (status "ok", no body crashed, final_position_error_m below 0.05 m);
an entry's "at_least" maps summary keys to the least value each may have.
Every entry must name a file beside SCENARIO, so that a renamed scenario cannot leave a stale
expectation behind. Prints the run's wall time and the figures checked. Standard library only.
"""

import json
import math
import os
import shutil
import subprocess
import sys
import time


def check(summary, expected):
    """The failures of summary.json against one expectation entry."""
    failures = []
    for key, want in expected.items():
        if key == "at_least":  # {summary key: the least value it may have}
            for name, least in want.items():
                value = summary.get(name)
                if not isinstance(value, (int, float)) or isinstance(value, bool) or not value >= least:
                    failures.append(f"{name} is {json.dumps(value)}, expected at least {least}")
            continue
        if key == "max_final_position_error_m":
            if want is None:
                continue
            error = summary.get("final_position_error_m")
            if not isinstance(error, (int, float)) or isinstance(error, bool) or not math.isfinite(error):
                failures.append(f"final_position_error_m is {json.dumps(error)}, expected a finite number")
            elif not error < want:
                failures.append(f"final_position_error_m is {error:.6g} m, expected below {want} m")
            continue
        if key not in summary:
            failures.append(f"summary.json has no key {json.dumps(key)} (expected {json.dumps(want)})")
        elif summary[key] != want or isinstance(summary[key], bool) != isinstance(want, bool):
            failures.append(f"{key} is {json.dumps(summary[key])}, expected {json.dumps(want)}")
    return failures


def main(argv):
    if len(argv) != 5:
        print("usage: scenario_runs_test.py FTASIM SCENARIO OUT_DIR EXPECTATIONS_JSON", file=sys.stderr)
        return 2
    ftasim, scenario, out, expectations_path = argv[1:]
    with open(expectations_path, encoding="utf-8") as f:
        expectations = json.load(f)
    folder = os.path.dirname(os.path.abspath(scenario))
    stale = [name for name in expectations["scenarios"] if not os.path.isfile(os.path.join(folder, name))]
    if stale:
        print(f"FAIL: {expectations_path} names scenarios that do not exist: {', '.join(stale)}", file=sys.stderr)
        return 1
    expected = expectations["scenarios"].get(os.path.basename(scenario), expectations["default"])

    shutil.rmtree(out, ignore_errors=True)  # a stale summary must not pass for this run's
    start = time.monotonic()
    result = subprocess.run([ftasim, "run", scenario, "--out", out], capture_output=True, text=True)
    seconds = time.monotonic() - start
    print(f"{scenario}: ftasim run took {seconds:.2f} s wall, exit status {result.returncode}")
    if result.returncode != 0:
        print(f"FAIL: exit status {result.returncode}, expected 0\n{result.stdout}{result.stderr}", file=sys.stderr)
        return 1
    path = os.path.join(out, "summary.json")
    try:
        with open(path, encoding="utf-8") as f:
            summary = json.load(f)
    except (OSError, ValueError) as e:
        print(f"FAIL: cannot read {path}: {e}", file=sys.stderr)
        return 1
    failures = check(summary, expected)
    for message in failures:
        print(f"FAIL: {message}", file=sys.stderr)
    if not failures:
        print("as expected: " + ", ".join(f"{k} {json.dumps(summary.get(k, v))}" for k, v in expected.items()
                                          if k not in ("max_final_position_error_m", "at_least"))
              + "".join(f", {k} {summary[k]:.6g} (at least {v})" for k, v in expected.get("at_least", {}).items())
              + f", final_position_error_m {summary['final_position_error_m']:.3g} m")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
