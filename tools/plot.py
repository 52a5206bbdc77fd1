#!/usr/bin/env python3
"""Plots the outputs of `ftasim run` as PNG figures.

    python3 tools/plot.py DIR [--out FOLDER] [--dpi N]

Reads DIR/timeseries.csv (one row per body per record time), DIR/summary.json, DIR/events.jsonl
and the rotor speed limits (DIR/replay.ftr's header, DIR/scenario.resolved.yaml), and writes into
FOLDER (default DIR):

    position.png       x, y, z of each body's geometric centre and their references [m]
    attitude.png       roll, pitch, yaw (Z-Y-X) and the yaw reference [deg]
    rotor_speeds.png   min / mean / max rotor speed of each body, with the speed limits [rad/s]
    thrust_margin.png  thrust with every rotor at its upper bound, and commanded thrust, over weight
    schedule.png       a self-assembly's plan (DIR/plan.json) as a Gantt chart: each body's take-off,
                       transfers and final approaches, its waits between them, the predicted and
                       the flown completion

Event times (waypoint, end of a stopped run, merge, fault ...) are drawn as thin vertical lines labelled by
type. Needs numpy and matplotlib only (Debian: python3-numpy python3-matplotlib). Problems are
reported as one line on stderr, with exit status 2. See docs/outputs.md.
"""

import argparse
import json
import os
import re
import struct
import sys
import warnings

PROG = "plot.py"
EXIT_USAGE = 2


def fail(message):
    print(f"{PROG}: {message}", file=sys.stderr)
    sys.exit(EXIT_USAGE)


def warn(message):
    print(f"{PROG}: warning: {message}", file=sys.stderr)


sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from system_python import require_numpy_and_matplotlib, save_figure  # noqa: E402

require_numpy_and_matplotlib(fail, "FTASIM_PLOT_REEXEC")
import numpy as np  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.patches  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.cm import ScalarMappable  # noqa: E402
from matplotlib.colors import Normalize  # noqa: E402
from matplotlib.transforms import ScaledTranslation  # noqa: E402

# The timeseries columns each figure needs (engine/recorder.cpp defines them).
POSITION = ["x_m", "y_m", "z_m"]
REFERENCE = ["ref_x_m", "ref_y_m", "ref_z_m"]
ATTITUDE = ["roll_deg", "pitch_deg", "yaw_deg", "ref_yaw_deg"]
SPEEDS = ["rotor_speed_min_rad_s", "rotor_speed_mean_rad_s", "rotor_speed_max_rad_s"]
THRUST = ["thrust_cmd_N", "thrust_max_N", "weight_N"]
REQUIRED = ["t_s", "body"] + POSITION + REFERENCE + ATTITUDE + SPEEDS + THRUST

# Per-body colours: tab10 up to ten bodies, a continuous map beyond.
MAX_LEGEND_BODIES = 10
EVENT_COLOURS = {"waypoint": "0.45", "end": "tab:red", "merge": "tab:green", "capture": "tab:olive",
                 "fault": "tab:purple"}


def drawn(e):
    """Whether an event gets a line: not the run's start (t = 0), nor its end when it ran its course."""
    kind = e.get("type")
    return kind != "start" and not (kind == "end" and e.get("status") == "ok")
MAX_EVENT_LABELS = 24
# Smallest y range drawn for positions and angles, so that numerical noise is not magnified.
MIN_SPAN_M = 0.02
MIN_SPAN_DEG = 1.0


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors, as the rest of ftasim reports them."""

    def error(self, message):
        fail(message)


# ---------------------------------------------------------------------------------------------
# Reading the outputs


def read_timeseries(path):
    """Returns {column: array} of a timeseries.csv, checking that every needed column is there."""
    try:
        with open(path, "r", encoding="utf-8") as f:
            header = f.readline().strip()
            if not header:
                fail(f"{path}: empty file (no header line)")
            columns = [c.strip() for c in header.split(",")]
            missing = [c for c in REQUIRED if c not in columns]
            if missing:
                fail(f"{path}: column {missing[0]} is missing" if len(missing) == 1
                     else f"{path}: columns {', '.join(missing)} are missing")
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")  # "input contained no data": reported below
                    data = np.loadtxt(f, delimiter=",", ndmin=2)
            except ValueError as e:
                fail(f"{path}: not a numeric table: {str(e).splitlines()[0]}")
    except OSError as e:
        fail(f"{path}: cannot read: {e.strerror}")
    if data.shape[0] == 0:
        fail(f"{path}: no data rows")
    if data.shape[1] != len(columns):
        fail(f"{path}: {data.shape[1]} values per row, {len(columns)} columns in the header")
    return {c: data[:, i] for i, c in enumerate(columns)}


def read_summary(path):
    try:
        with open(path, "r", encoding="utf-8") as f:
            return json.load(f)
    except FileNotFoundError:
        warn(f"{path} is missing (the run did not finish?); titles show no status")
    except (OSError, ValueError) as e:
        warn(f"{path}: cannot read it ({e}); titles show no status")
    return {}


def read_events(path):
    """The events of events.jsonl, one JSON object a line, without exact duplicates."""
    events, seen = [], set()
    try:
        with open(path, "r", encoding="utf-8") as f:
            for n, line in enumerate(f, 1):
                if not line.strip():
                    continue
                try:
                    e = json.loads(line)
                    t = float(e["t"])
                except (ValueError, KeyError, TypeError):
                    warn(f"{path}:{n}: not an event (a JSON object with a number \"t\"); skipped")
                    continue
                key = json.dumps(e, sort_keys=True)
                if key not in seen:
                    seen.add(key)
                    events.append(dict(e, t=t))
    except FileNotFoundError:
        pass
    except OSError as e:
        warn(f"{path}: cannot read it ({e.strerror}); no events drawn")
    return events


def replay_header(path):
    """The JSON header of a replay.ftr (docs/replay-format.md), or None."""
    try:
        with open(path, "rb") as f:
            head = f.read(32)
            if len(head) < 32 or head[:8] != b"FTREPLAY" or head[16:20] != b"HEAD":
                return None
            (length,) = struct.unpack_from("<I", head, 24)
            return json.loads(f.read(length))
    except (OSError, ValueError):
        return None


def resolved_rotor_limits(path):
    """module.rotor.speed_min_rad_s and speed_max_rad_s of a scenario.resolved.yaml (or None)."""
    try:
        with open(path, "r", encoding="utf-8") as f:
            text = f.read()
    except OSError:
        return None, None
    try:
        import yaml

        rotor = (yaml.safe_load(text) or {}).get("module", {}).get("rotor", {})
        lo, hi = rotor.get("speed_min_rad_s"), rotor.get("speed_max_rad_s")
        return (float(lo) if lo is not None else None, float(hi) if hi is not None else None)
    except Exception:  # no PyYAML, or not what we expect: the resolved file's own layout
        pass
    # The resolved file is written by ftasim, one key a line; these two keys exist only under
    # module.rotor.
    number = r"([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)"
    values = []
    for key in ("speed_min_rad_s", "speed_max_rad_s"):
        m = re.search(rf"^\s+{key}:\s*{number}\s*(?:#.*)?$", text, re.MULTILINE)
        values.append(float(m.group(1)) if m else None)
    return tuple(values)


def rotor_limits(folder):
    lo, hi = resolved_rotor_limits(os.path.join(folder, "scenario.resolved.yaml"))
    header = replay_header(os.path.join(folder, "replay.ftr"))
    if header and isinstance(header.get("rotor_speed_max_rad_s"), (int, float)):
        hi = float(header["rotor_speed_max_rad_s"])
    return lo, hi


# ---------------------------------------------------------------------------------------------
# Drawing


def style():
    plt.rcParams.update({
        "font.size": 9,
        "axes.titlesize": 10,
        "axes.labelsize": 9,
        "legend.fontsize": 8,
        "xtick.labelsize": 8,
        "ytick.labelsize": 8,
        "axes.grid": True,
        "axes.formatter.limits": (-3, 4),
        "axes.formatter.use_mathtext": True,
        "axes.formatter.useoffset": False,
        "grid.alpha": 0.35,
        "grid.linewidth": 0.6,
        "lines.linewidth": 1.3,
        "savefig.dpi": 150,
        "figure.constrained_layout.use": True,
    })


def body_colours(bodies):
    if len(bodies) <= MAX_LEGEND_BODIES:
        cycle = plt.get_cmap("tab10")
        return {b: cycle(i % 10) for i, b in enumerate(bodies)}
    cmap = plt.get_cmap("viridis")
    return {b: cmap(i / (len(bodies) - 1)) for i, b in enumerate(bodies)}


def title(summary, what, fallback_name):
    name = summary.get("scenario") or fallback_name
    parts = [f"status {summary['status']}" if "status" in summary else "status unknown (no summary.json)"]
    if isinstance(summary.get("duration_s"), (int, float)):
        parts.append(f"{summary['duration_s']:g} s")
    for key, one, many in (("bodies", "body", "bodies"), ("rotors", "rotor", "rotors")):
        if isinstance(summary.get(key), int):
            parts.append(f"{summary[key]} {one if summary[key] == 1 else many}")
    return f"{name}: {what}\n" + ", ".join(parts)


def event_label(e):
    kind = str(e.get("type", "event"))
    if "status" in e:
        return f"{kind}: {e['status']}"
    if kind == "waypoint" and "waypoint" in e:
        return f"wp {e['waypoint']}" + (f" b{e['body']}" if "body" in e else "")
    return kind


def draw_events(axes, events, t_end, t_start=0.0):
    """Thin vertical lines at the events' times on every axes, labelled on the top one."""
    shown = [e for e in events if drawn(e) and t_start - 1e-9 <= e["t"] <= t_end + 1e-9]
    if not shown:
        return []
    # One label per time and type (several bodies reaching waypoints at once share one line).
    groups = {}
    for e in shown:
        groups.setdefault((round(e["t"], 9), str(e.get("type", "event"))), []).append(e)
    handles = {}
    for (t, kind), group in sorted(groups.items()):
        colour = EVENT_COLOURS.get(kind, "tab:brown")
        for ax in axes:
            ax.axvline(t, color=colour, linewidth=0.7, linestyle=(0, (4, 2)), alpha=0.8, zorder=1)
        handles.setdefault(kind, Line2D([], [], color=colour, linewidth=0.7, linestyle=(0, (4, 2)),
                                        label=f"event: {kind}"))
        if len(groups) <= MAX_EVENT_LABELS:
            text = event_label(group[0]) if len(group) == 1 else f"{kind} x{len(group)}"
            # Right of the line, or left of it near the right edge (a crash at the last sample).
            right = t <= t_start + 0.94 * (t_end - t_start)
            axes[0].annotate(text, xy=(t, 1.0), xycoords=("data", "axes fraction"), xytext=(2 if right else -2, -2),
                             textcoords="offset points", rotation=90, ha="left" if right else "right", va="top",
                             fontsize=6.5, color=colour, clip_on=True,
                             bbox=dict(boxstyle="square,pad=0.15", facecolor="white", edgecolor="none", alpha=0.75))
    return list(handles.values())


def per_body(ts):
    """[(body id, row mask)] in body order."""
    ids = np.unique(ts["body"]).astype(int)
    return [(b, ts["body"] == b) for b in ids]


def finish(fig, axes, ctx, extra_handles, colours, name):
    """Events, axis limits, the legend (a colour bar for many bodies); writes FOLDER/name."""
    events, t_end, folder, dpi = ctx["events"], ctx["t_end"], ctx["out"], ctx["dpi"]
    event_handles = draw_events(axes, events, t_end)
    body_handles = body_legend(colours)
    if len(colours) > MAX_LEGEND_BODIES:
        ids = list(colours)
        mappable = ScalarMappable(norm=Normalize(min(ids), max(ids)), cmap=plt.get_cmap("viridis"))
        fig.colorbar(mappable, ax=axes, label="body id", aspect=40, pad=0.015)
    for ax in axes:
        ax.set_xlim(0.0, t_end if t_end > 0 else 1.0)
    axes[-1].set_xlabel("time t [s]")
    handles = body_handles + extra_handles + event_handles
    if handles:
        # matplotlib fills a legend's columns first: reorder so that it reads left to right.
        ncol = min(len(handles), 4)
        rows = -(-len(handles) // ncol)
        grid = [handles[r * ncol:(r + 1) * ncol] for r in range(rows)]
        handles = [row[c] for c in range(ncol) for row in grid if c < len(row)]
        # Below the time axis, clear of its label (matplotlib 3.6 has no "outside" legends).
        below = axes[-1].transAxes + ScaledTranslation(0.0, -0.42, fig.dpi_scale_trans)
        axes[-1].legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0), bbox_transform=below,
                        ncol=ncol, frameon=False)
    path = os.path.join(folder, name)
    save_figure(fig, path, dpi, fail)
    return path


def body_legend(colours):
    if len(colours) > MAX_LEGEND_BODIES:
        return []  # a colour bar instead
    return [Line2D([], [], color=c, label=f"body {b}") for b, c in colours.items()]


def at_least(ax, span):
    """Widens the y range to at least `span` about its middle: hover noise of 1e-13 m stays flat."""
    lo, hi = ax.get_ylim()
    if np.isfinite(lo) and np.isfinite(hi) and hi - lo < span:
        mid = 0.5 * (lo + hi)
        ax.set_ylim(mid - 0.5 * span, mid + 0.5 * span)


def plot_position(ts, bodies, colours, ctx):
    fig, axes = plt.subplots(3, 1, figsize=(7.0, 6.6), sharex=True)
    for ax, col, ref, label in zip(axes, POSITION, REFERENCE, ["x [m]", "y [m]", "z [m]"]):
        for b, m in bodies:
            ax.plot(ts["t_s"][m], ts[col][m], color=colours[b], zorder=3)
            ax.plot(ts["t_s"][m], ts[ref][m], color=colours[b], linestyle="--", linewidth=1.0, alpha=0.85, zorder=2)
        ax.set_ylabel(label)
        at_least(ax, MIN_SPAN_M)
    axes[0].set_title(title(ctx["summary"], "position of the geometric centre (world frame)", ctx["name"]))
    styles = [Line2D([], [], color="0.2", label="measured"),
              Line2D([], [], color="0.2", linestyle="--", linewidth=1.0, label="reference")]
    return finish(fig, list(axes), ctx, styles, colours, "position.png")


def unwrap_deg(a):
    return np.degrees(np.unwrap(np.radians(a)))


def plot_attitude(ts, bodies, colours, ctx):
    fig, axes = plt.subplots(3, 1, figsize=(7.0, 6.6), sharex=True)
    for b, m in bodies:
        t = ts["t_s"][m]
        axes[0].plot(t, ts["roll_deg"][m], color=colours[b])
        axes[1].plot(t, ts["pitch_deg"][m], color=colours[b])
        # Yaw is reported in (-180, 180]: unwrap it, and draw the reference at its equivalent
        # (mod 360) nearest the measured heading, so that the gap shown is the heading error.
        yaw = unwrap_deg(ts["yaw_deg"][m])
        ref = ts["ref_yaw_deg"][m]
        ref = ref + 360.0 * np.round((yaw - ref) / 360.0)
        axes[2].plot(t, yaw, color=colours[b], zorder=3)
        axes[2].plot(t, ref, color=colours[b], linestyle="--", linewidth=1.0, alpha=0.85, zorder=2)
    axes[0].set_ylabel("roll φ [deg]")
    axes[1].set_ylabel("pitch θ [deg]")
    axes[2].set_ylabel("yaw ψ [deg]")
    for ax in axes:
        at_least(ax, MIN_SPAN_DEG)
    axes[0].set_title(title(ctx["summary"], "attitude (Z-Y-X Euler angles)", ctx["name"]))
    styles = [Line2D([], [], color="0.2", label="measured"),
              Line2D([], [], color="0.2", linestyle="--", linewidth=1.0, label="yaw reference")]
    return finish(fig, list(axes), ctx, styles, colours, "attitude.png")


def saturated_spans(ts):
    """[(t0, t1)] intervals during which any body's allocation was saturated."""
    if "saturated" not in ts:
        return []
    times = np.unique(ts["t_s"])
    sat = np.zeros(times.shape, dtype=bool)
    idx = np.searchsorted(times, ts["t_s"])
    np.logical_or.at(sat, idx, ts["saturated"] > 0.5)
    spans, start = [], None
    for i, s in enumerate(sat):
        if s and start is None:
            start = i
        if start is not None and (not s or i == len(sat) - 1):
            end = i if s else i - 1
            half = 0.5 * (times[1] - times[0]) if len(times) > 1 else 0.0
            spans.append((times[start] - half, times[end] + half))
            start = None
    return spans


def shade_saturation(axes, ts):
    spans = saturated_spans(ts)
    for ax in axes:
        for t0, t1 in spans:
            ax.axvspan(t0, t1, color="tab:red", alpha=0.10, linewidth=0, zorder=0)
    if spans:
        return [matplotlib.patches.Patch(color="tab:red", alpha=0.15, label="allocation saturated")]
    return []


def plot_rotor_speeds(ts, bodies, colours, ctx):
    fig, ax = plt.subplots(1, 1, figsize=(7.0, 4.2))
    for b, m in bodies:
        t = ts["t_s"][m]
        ax.fill_between(t, ts["rotor_speed_min_rad_s"][m], ts["rotor_speed_max_rad_s"][m], color=colours[b],
                        alpha=0.18, linewidth=0, zorder=2)
        ax.plot(t, ts["rotor_speed_min_rad_s"][m], color=colours[b], linewidth=0.6, alpha=0.8, zorder=3)
        ax.plot(t, ts["rotor_speed_max_rad_s"][m], color=colours[b], linewidth=0.6, alpha=0.8, zorder=3)
        ax.plot(t, ts["rotor_speed_mean_rad_s"][m], color=colours[b], zorder=4)
    extra = [Line2D([], [], color="0.2", label="mean"),
             matplotlib.patches.Patch(color="0.2", alpha=0.25, label="min to max")]
    lo, hi = ctx["limits"]
    for value in (lo, hi):
        if value is not None:
            ax.axhline(value, color="k", linewidth=0.9, linestyle=":", zorder=1)
    limits = [f"{word} {value:g}" for word, value in (("min", lo), ("max", hi)) if value is not None]
    if limits:
        extra.append(Line2D([], [], color="k", linewidth=0.9, linestyle=":",
                            label=f"limits: {', '.join(limits)} rad/s"))
    if hi is not None:
        top = max(hi, float(np.nanmax(ts["rotor_speed_max_rad_s"])))
        ax.set_ylim(0.0, 1.06 * top)
    else:
        ax.set_ylim(bottom=0.0)
    extra += shade_saturation([ax], ts)
    ax.set_ylabel("rotor speed ω [rad/s]")
    ax.set_title(title(ctx["summary"], "rotor speeds per body", ctx["name"]))
    return finish(fig, [ax], ctx, extra, colours, "rotor_speeds.png")


def plot_thrust_margin(ts, bodies, colours, ctx):
    fig, ax = plt.subplots(1, 1, figsize=(7.0, 4.2))
    with np.errstate(divide="ignore", invalid="ignore"):
        for b, m in bodies:
            t, w = ts["t_s"][m], ts["weight_N"][m]
            ax.plot(t, ts["thrust_max_N"][m] / w, color=colours[b], zorder=3)
            ax.plot(t, ts["thrust_cmd_N"][m] / w, color=colours[b], linestyle="--", linewidth=1.0, zorder=3)
    ax.axhline(1.0, color="k", linewidth=0.9, linestyle=":", zorder=1)
    ax.set_ylim(bottom=0.0)
    extra = [Line2D([], [], color="0.2", label="available: T_max / W"),
             Line2D([], [], color="0.2", linestyle="--", linewidth=1.0, label="commanded: T_cmd / W"),
             Line2D([], [], color="k", linewidth=0.9, linestyle=":", label="hover: T = W")]
    extra += shade_saturation([ax], ts)
    ax.set_ylabel("thrust / weight [-]")
    ax.set_title(title(ctx["summary"], "thrust margin (T_max: every rotor at its upper bound)", ctx["name"]))
    return finish(fig, [ax], ctx, extra, colours, "thrust_margin.png")


KIND_COLOURS = {"take_off": "#999999", "transfer": "#4477aa", "approach": "#ee7733"}


def plot_schedule(plan, events, modules, ctx):
    """The plan's flights by body (a module, or the group it receives, in the order of their
    rows), with the predicted completion and the flown one (the merge of all modules)."""
    flights = plan["flights"]
    rows = sorted({(f["level"], f["body"]) for f in flights}, key=lambda r: (r[0], r[1]))
    index = {r: i for i, r in enumerate(rows)}
    height = max(3.0, 0.22 * len(rows) + 1.6)
    fig, ax = plt.subplots(figsize=(8.0, height))
    last_end = {}
    for f in flights:
        y = index[(f["level"], f["body"])]
        t0, t1 = f["depart_s"], f["arrive_s"]
        ax.barh(y, t1 - t0, left=t0, height=0.7, color=KIND_COLOURS.get(f["kind"], "0.5"), zorder=3)
        key = (f["level"], f["body"])
        last_end[key] = max(last_end.get(key, 0.0), t1)
    predicted = plan.get("predicted_assembly_time_s")
    flown = None
    for e in events:
        if e.get("type") == "merge" and len(e.get("modules", [])) == modules:
            flown = e["t"]
    # A body's wait after its last flight, until the target completes (it holds its place).
    end = max([predicted or 0.0, flown or 0.0] + list(last_end.values()))
    for key, t in last_end.items():
        ax.barh(index[key], end - t, left=t, height=0.25, color="#dddddd", zorder=2)
    ax.set_yticks(range(len(rows)))
    ax.set_yticklabels([f"module {b}" if lv == 0 else f"level {lv}: {b}..{b + 4 ** lv - 1}" for lv, b in rows])
    ax.invert_yaxis()
    handles = [Line2D([], [], color=c, linewidth=6, label=k.replace("_", "-")) for k, c in KIND_COLOURS.items()]
    if predicted is not None:
        ax.axvline(predicted, color="#228833", linestyle="--", linewidth=1.2, zorder=4)
        handles.append(Line2D([], [], color="#228833", linestyle="--", label=f"predicted {predicted:.1f} s"))
    if flown is not None:
        ax.axvline(flown, color="#aa3377", linewidth=1.2, zorder=4)
        handles.append(Line2D([], [], color="#aa3377", label=f"flown {flown:.1f} s"))
    ax.set_xlim(0.0, end * 1.03 if end > 0 else 1.0)
    ax.set_xlabel("time t [s]")
    ax.set_title(title(ctx["summary"], "self-assembly schedule (the plan's flights)", ctx["name"]))
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.5 / height), ncol=len(handles),
              fontsize="small", frameon=False)
    fig.tight_layout()
    path = os.path.join(ctx["out"], "schedule.png")
    save_figure(fig, path, ctx["dpi"], fail)
    return path


def read_plan(path):
    try:
        with open(path, encoding="utf-8") as f:
            plan = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{path}: cannot read the plan: {e}")
    if not isinstance(plan, dict) or not isinstance(plan.get("flights"), list):
        fail(f"{path}: not a plan of `ftasim plan` (no flights)")
    return plan


def main(argv):
    parser = Parser(prog=PROG, description="Plots the outputs of `ftasim run` (see docs/outputs.md).")
    parser.add_argument("dir", metavar="DIR", help="an output folder of `ftasim run`")
    parser.add_argument("--out", metavar="FOLDER", help="where to write the PNGs (default: DIR)")
    parser.add_argument("--dpi", type=int, default=150, help="resolution of the PNGs (default: 150)")
    args = parser.parse_args(argv)
    if args.dpi <= 0 or args.dpi > 1200:
        fail(f"--dpi: expected 1..1200, got {args.dpi}")
    folder = args.dir
    if not os.path.isdir(folder):
        fail(f"{folder}: no such folder" if not os.path.exists(folder) else f"{folder}: not a folder")
    csv = os.path.join(folder, "timeseries.csv")
    if not os.path.isfile(csv):
        fail(f"{csv}: no such file (is {folder} an output folder of `ftasim run`?)")
    out = args.out or folder
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        fail(f"{out}: cannot create the folder: {e.strerror}")

    ts = read_timeseries(csv)
    summary = read_summary(os.path.join(folder, "summary.json"))
    events = read_events(os.path.join(folder, "events.jsonl"))
    bodies = per_body(ts)
    colours = body_colours([b for b, _ in bodies])
    ctx = {
        "summary": summary,
        "events": events,
        "name": os.path.basename(os.path.normpath(folder)),
        "t_end": float(np.nanmax(ts["t_s"])),
        "limits": rotor_limits(folder),
        "out": out,
        "dpi": args.dpi,
    }
    style()
    written = [plot(ts, bodies, colours, ctx)
               for plot in (plot_position, plot_attitude, plot_rotor_speeds, plot_thrust_margin)]
    plan_path = os.path.join(folder, "plan.json")
    if os.path.isfile(plan_path):
        written.append(plot_schedule(read_plan(plan_path), events, int(summary.get("modules", 0)), ctx))
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
