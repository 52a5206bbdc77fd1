#!/usr/bin/env python3
"""ctest scenario.<name>: `ftasim run` flies one file of scenarios/ to a settled end.

    python3 tests/tools/scenario_runs_test.py FTASIM SCENARIO OUT_DIR

Runs `FTASIM run SCENARIO --out OUT_DIR` and checks that it exits 0, that OUT_DIR/summary.json
says "status": "ok", and that final_position_error_m is below 0.05 m. Prints the run's wall time
and the summary's figures. Standard library only.
"""

import json
import math
import os
import shutil
import subprocess
import sys
import time

MAX_FINAL_ERROR_M = 0.05


def main(argv):
    if len(argv) != 4:
        print("usage: scenario_runs_test.py FTASIM SCENARIO OUT_DIR", file=sys.stderr)
        return 2
    ftasim, scenario, out = argv[1:]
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
    failures = []
    status = summary.get("status")
    if status != "ok":
        failures.append(f'"status": {json.dumps(status)}, expected "ok"')
    error = summary.get("final_position_error_m")
    if not isinstance(error, (int, float)) or isinstance(error, bool) or not math.isfinite(error):
        failures.append(f"final_position_error_m is {json.dumps(error)}, expected a finite number")
    elif not error < MAX_FINAL_ERROR_M:
        failures.append(f"final_position_error_m is {error:.6g} m, expected below {MAX_FINAL_ERROR_M} m")
    else:
        print(f"status ok, final_position_error_m {error:.3g} m")
    for message in failures:
        print(f"FAIL: {message}", file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
