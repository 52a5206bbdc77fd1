#!/usr/bin/env python3
"""The SHA-256 of every scenario's outputs against tests/tools/scenario_output_hashes.json: a refactor keeps them.

Usage: scenario_output_hashes_test.py FTASIM SOURCE_DIR WORK_DIR [--update]
Each file of scenarios/ is run from SOURCE_DIR (so summary.json's "source" is the same relative
path everywhere) into WORK_DIR; summary.json, timeseries.csv, events.jsonl and replay.ftr are
hashed, and latch_loads.csv where the scenario asks for latch loads. A commit that changes a scenario's outputs on purpose reruns this with --update and says
in its message which outputs changed and why.
"""
import hashlib
import json
import os
import shutil
import subprocess
import sys

HASHED = ("summary.json", "timeseries.csv", "events.jsonl", "replay.ftr")
OPTIONAL = ("latch_loads.csv",)  # hashed where written (outputs.latch_loads)


def hashes_of(ftasim, source_dir, work_dir):
    out = {}
    for name in sorted(os.listdir(os.path.join(source_dir, "scenarios"))):
        if not name.endswith(".yaml"):
            continue
        run_dir = os.path.join(work_dir, name[:-5])
        shutil.rmtree(run_dir, ignore_errors=True)
        subprocess.run([ftasim, "run", "scenarios/" + name, "--out", run_dir], cwd=source_dir, check=True,
                       stdout=subprocess.DEVNULL)
        out[name] = {f: hashlib.sha256(open(os.path.join(run_dir, f), "rb").read()).hexdigest() for f in HASHED
                     + tuple(f for f in OPTIONAL if os.path.exists(os.path.join(run_dir, f)))}
        shutil.rmtree(run_dir)
    return out


def main():
    ftasim, source_dir, work_dir = sys.argv[1:4]
    fixture = os.path.join(source_dir, "tests", "tools", "scenario_output_hashes.json")
    got = hashes_of(ftasim, source_dir, work_dir)
    if "--update" in sys.argv[4:]:
        with open(fixture + ".tmp", "w") as f:
            json.dump(got, f, indent=2, sort_keys=True)
            f.write("\n")
        os.replace(fixture + ".tmp", fixture)
        print(f"wrote {fixture}: {len(got)} scenarios")
        return 0
    expected = json.load(open(fixture))
    differ = []
    for name in sorted(set(got) | set(expected)):
        if name not in expected:
            differ.append(f"{name}: not in the fixture (run with --update and commit it)")
        elif name not in got:
            differ.append(f"{name}: in the fixture but not in scenarios/")
        else:
            differ += [f"{name}: {f} differs" for f in sorted(set(got[name]) | set(expected[name]))
                       if got[name].get(f) != expected[name].get(f)]
    for line in differ:
        print(line)
    print(f"{len(got) - len({d.split(':')[0] for d in differ})} passed, {len({d.split(':')[0] for d in differ})} failed")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
