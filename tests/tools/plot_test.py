#!/usr/bin/env python3
"""ctest plot_script: ftasim runs the default scenario, tools/plot.py plots it.

    python3 tests/tools/plot_test.py FTASIM SOURCE_DIR [WORK_DIR]

Checks that the four figures are written, are PNG files of a sensible size, and that bad input
(a missing folder, a timeseries without a needed column) exits 2 with one line on stderr.
Standard library only; plot.py runs under this interpreter (it finds the system's numpy and
matplotlib itself when this one has none).
"""

import os
import shutil
import struct
import subprocess
import sys
import tempfile

FIGURES = ["position.png", "attitude.png", "rotor_speeds.png", "thrust_margin.png"]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
MIN_BYTES = 10_000  # a figure with axes, text and curves at 150 dpi is far larger
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print(f"FAIL: {message}", file=sys.stderr)
    return condition


def run(args):
    return subprocess.run(args, capture_output=True, text=True, timeout=240)


def check_one_line_error(result, what, mention):
    lines = result.stderr.strip().splitlines()
    check(result.returncode == 2, f"{what}: exit status {result.returncode}, expected 2")
    check(len(lines) == 1, f"{what}: {len(lines)} lines on stderr, expected one: {result.stderr!r}")
    check(bool(lines) and mention in lines[0], f"{what}: the message does not name {mention!r}: {result.stderr!r}")
    check(result.stdout == "", f"{what}: printed on stdout: {result.stdout!r}")


def check_png(path):
    if not check(os.path.isfile(path), f"{path} was not written"):
        return
    with open(path, "rb") as f:
        head = f.read(24)
    size = os.path.getsize(path)
    check(head[:8] == PNG_MAGIC, f"{path}: not a PNG (starts {head[:8]!r})")
    check(head[12:16] == b"IHDR", f"{path}: no IHDR chunk first")
    if len(head) == 24:
        width, height = struct.unpack(">II", head[16:24])
        check(width >= 600 and height >= 400, f"{path}: {width} x {height} pixels, expected at least 600 x 400")
    check(size > MIN_BYTES, f"{path}: {size} bytes, expected more than {MIN_BYTES}")


def main(argv):
    if len(argv) not in (2, 3):
        print("usage: plot_test.py FTASIM SOURCE_DIR [WORK_DIR]", file=sys.stderr)
        return 2
    ftasim, source = os.path.abspath(argv[0]), os.path.abspath(argv[1])
    work = os.path.abspath(argv[2]) if len(argv) == 3 else tempfile.mkdtemp(prefix="ftasim_plot_test_")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    plot = os.path.join(source, "tools", "plot.py")
    out = os.path.join(work, "run")

    # 1. The default scenario's outputs.
    r = run([ftasim, "run", os.path.join(source, "scenarios", "default.yaml"), "--out", out])
    if not check(r.returncode == 0, f"ftasim run exited {r.returncode}: {r.stderr.strip()}"):
        return 1
    check(os.path.isfile(os.path.join(out, "summary.json")), "ftasim run wrote no summary.json")

    # 2. Plotted into the run's folder (the default) and into another one (--out).
    r = run([sys.executable, plot, out])
    check(r.returncode == 0, f"plot.py DIR exited {r.returncode}: {r.stderr.strip()}")
    for name in FIGURES:
        check_png(os.path.join(out, name))
    check(len(r.stdout.splitlines()) == len(FIGURES), f"plot.py printed {r.stdout!r}, expected the four paths")
    elsewhere = os.path.join(work, "figures", "nested")
    r = run([sys.executable, plot, out, "--out", elsewhere])
    check(r.returncode == 0, f"plot.py DIR --out FOLDER exited {r.returncode}: {r.stderr.strip()}")
    for name in FIGURES:
        check_png(os.path.join(elsewhere, name))
    leftovers = [n for n in os.listdir(elsewhere) if ".tmp." in n]
    check(not leftovers, f"temporaries left behind: {leftovers}")

    # 3. Bad input: one line, exit 2.
    missing = os.path.join(work, "no_such_run")
    check_one_line_error(run([sys.executable, plot, missing]), "a missing DIR", missing)
    no_csv = os.path.join(work, "no_csv")
    os.makedirs(no_csv)
    check_one_line_error(run([sys.executable, plot, no_csv]), "a DIR without timeseries.csv", "timeseries.csv")
    cut = os.path.join(work, "cut_column")
    os.makedirs(cut)
    with open(os.path.join(out, "timeseries.csv")) as src, open(os.path.join(cut, "timeseries.csv"), "w") as dst:
        header = src.readline().rstrip("\n").split(",")
        drop = header.index("thrust_max_N")
        dst.write(",".join(c for i, c in enumerate(header) if i != drop) + "\n")
        for line in src:
            fields = line.rstrip("\n").split(",")
            dst.write(",".join(v for i, v in enumerate(fields) if i != drop) + "\n")
    check_one_line_error(run([sys.executable, plot, cut]), "a timeseries without thrust_max_N", "thrust_max_N")
    check(not any(os.path.exists(os.path.join(cut, n)) for n in FIGURES), "figures written despite the error")

    # 4. A self-assembly's folder (plan.json beside the outputs) gets its schedule too; a plan
    # that is not one is one line, exit 2.
    sa = os.path.join(work, "self_assembly")
    r = run([ftasim, "run", os.path.join(source, "scenarios", "self_assembly_level1.yaml"), "--out", sa])
    if check(r.returncode == 0, f"ftasim run (self-assembly) exited {r.returncode}: {r.stderr.strip()}"):
        r = run([sys.executable, plot, sa])
        check(r.returncode == 0, f"plot.py on a self-assembly exited {r.returncode}: {r.stderr.strip()}")
        for name in FIGURES + ["schedule.png"]:
            check_png(os.path.join(sa, name))
        check(len(r.stdout.splitlines()) == len(FIGURES) + 1, f"plot.py printed {r.stdout!r}, expected five paths")
        with open(os.path.join(sa, "plan.json"), "w") as f:
            f.write('{"planned": true}')
        check_one_line_error(run([sys.executable, plot, sa]), "a plan.json without flights", "plan.json")

    if failures:
        print(f"{len(failures)} check(s) failed", file=sys.stderr)
        return 1
    print(f"plot_script: ok ({len(FIGURES)} figures twice, a schedule, 4 error cases) in {work}")
    if len(argv) == 2:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
