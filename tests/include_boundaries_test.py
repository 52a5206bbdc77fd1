#!/usr/bin/env python3
"""Who may include whom (docs/architecture.md, "Libraries"): fails on any include across a library boundary.

Usage: include_boundaries_test.py SOURCE_DIR --compile-commands FILE --bullet-includes DIR[,DIR]
           --adapter-dir DIR --replay-dir DIR --replay-sources A.cpp[,B.cpp...]
CMake passes the adapter's folder and the replay leaf's folder and sources from the targets
themselves (ftasim_bullet, ftasim_replay), so a file added to either is covered without editing
this script. Each rule is first run on a small tree with one planted violation (self_test), so a
rule that stopped matching (a typo in a pattern, a renamed folder) fails here instead of passing
silently.
"""
import json
import os
import re
import shlex
import sys
import tempfile

SOURCE_EXT = (".h", ".hpp", ".cpp", ".cc", ".cxx", ".inl", ".ipp")
SCANNED = ("assembly", "engine", "tools", "tests", "planning")

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.M)
# Bullet's headers however they are spelled: the top-level bt*.h (btBulletDynamicsCommon.h),
# its folders (BulletDynamics/, BulletCollision/, LinearMath/, Bullet3Common/, ...), with or
# without the bullet/ prefix of its install folder.
BULLET = re.compile(r"^(bullet/)?(bt[A-Za-z0-9_]*\.h|Bullet[A-Za-z0-9_]*/|LinearMath/)")
# What assembly/ never sees: the reference the engine is checked against is pure math on Eigen.
ASSEMBLY_FORBIDDEN = re.compile(r"^(tbb/|oneapi/|ompl/|EGL/|GLES\d*/|GL/|engine/|tools/|planning/)")
# The engine's plain data and math headers: types and inline code that call nothing the engine
# defines. The adapter may read these and no other engine header, so the engine links it
# without a cycle.
ADAPTER_ENGINE_HEADERS = {
    "engine/body_model.h",
    "engine/body_state.h",
    "engine/slot_pull.h",
    "engine/rotation_vector.h",
    "engine/scenario.h",
    "engine/world_state.h",
    "engine/state_hash.h",
    "engine/demand.h",
    "engine/stable_id.h",
}
# The adapter's public face: Bullet-free, the one adapter header the rest may include.
ADAPTER_PUBLIC = ("physics_world.h",)
# planning/ decides on assembly/'s math and OMPL: of the engine it reads only the Spec's plain
# types (engine/scenario.h: obstacles, planning settings) and the simulator's one documented
# generator (engine/random_stream.h, header-only), and nothing of Bullet, TBB, EGL or tools/.
PLANNING_ENGINE_HEADERS = {"engine/scenario.h", "engine/random_stream.h"}
PLANNING_FORBIDDEN = re.compile(r"^(tbb/|oneapi/|EGL/|GLES\d*/|GL/|tools/)")
# The replay leaf includes only its own headers and the Spec's constants (engine/scenario.h,
# header-only: replay_file.cpp bounds a replay's level by scenario::kMaxLevel).
REPLAY_EXTRA = {"engine/scenario.h"}


def includes_of(path):
    with open(path, encoding="utf-8", errors="replace") as f:
        text = f.read()
    for m in INCLUDE.finditer(text):
        line = text.count("\n", 0, m.start()) + 1
        yield line, m.group(2).strip()


def sources(root):
    for top in SCANNED:
        base = os.path.join(root, top)
        for dirpath, dirnames, filenames in os.walk(base):
            dirnames.sort()
            for name in sorted(filenames):
                if name.endswith(SOURCE_EXT):
                    full = os.path.join(dirpath, name)
                    yield os.path.relpath(full, root).replace(os.sep, "/"), full


def under(rel, folder):
    return rel == folder or rel.startswith(folder.rstrip("/") + "/")


def check_includes(root, adapter_dir, replay_headers):
    """Violations of the include rules in the tree at root, as 'file:line: message'."""
    adapter_tests = "tests/" + adapter_dir
    adapter_public = {f"{adapter_dir}/{h}" for h in ADAPTER_PUBLIC}
    replay_allowed = set(replay_headers) | REPLAY_EXTRA
    replay_files = set()
    for h in replay_headers:
        stem = h[: -len(".h")]
        replay_files |= {h, stem + ".cpp"}
    out = []
    for rel, full in sources(root):
        in_adapter = under(rel, adapter_dir)
        in_adapter_tests = under(rel, adapter_tests)
        in_render = under(rel, "tools/render") or under(rel, "tests/tools/render")
        for line, inc in includes_of(full):
            where = f"{rel}:{line}: #include {inc}"
            if BULLET.match(inc):
                if rel in adapter_public:
                    out.append(f"{where}: the adapter's public header stays Bullet-free (the engine includes it)")
                elif not (in_adapter or in_adapter_tests):
                    out.append(f"{where}: Bullet is included only inside the adapter ({adapter_dir}/)")
            if under(inc, adapter_dir) and inc not in adapter_public and not (in_adapter or in_adapter_tests):
                out.append(f"{where}: outside the adapter only {', '.join(sorted(adapter_public))} may be included")
            if under(rel, "assembly") and ASSEMBLY_FORBIDDEN.match(inc):
                out.append(f"{where}: assembly/ includes only Eigen, the standard library and itself")
            if under(rel, "planning") and (PLANNING_FORBIDDEN.match(inc) or
                                           (inc.startswith("engine/") and inc not in PLANNING_ENGINE_HEADERS)):
                out.append(f"{where}: planning/ includes only assembly/, OMPL, Eigen, the standard library, itself "
                           f"and {', '.join(sorted(PLANNING_ENGINE_HEADERS))}")
            if in_adapter and inc.startswith("engine/") and not under(inc, adapter_dir) and inc not in ADAPTER_ENGINE_HEADERS:
                out.append(f"{where}: the adapter reads only the engine's data headers "
                           f"({', '.join(sorted(ADAPTER_ENGINE_HEADERS))})")
            if in_render and inc.startswith("engine/") and inc not in replay_headers:
                out.append(f"{where}: the renderer includes only the replay leaf's headers "
                           f"({', '.join(sorted(replay_headers))})")
            if in_render and inc.startswith("tools/") and not under(inc, "tools/render"):
                out.append(f"{where}: the renderer includes nothing of tools/ outside tools/render/")
            if rel in replay_files and inc.startswith("engine/") and inc not in replay_allowed:
                out.append(f"{where}: the replay leaf includes only its own headers and engine/scenario.h")
    return out


def include_dirs(command_args):
    args = iter(command_args)
    for a in args:
        for flag in ("-isystem", "-I", "-iquote", "-idirafter"):
            if a == flag:
                yield os.path.normpath(next(args, ""))
            elif a.startswith(flag) and len(a) > len(flag):
                yield os.path.normpath(a[len(flag):])


def check_compile_commands(root, entries, bullet_dirs, adapter_dir):
    """Every compile that gets a Bullet include folder is one of the adapter's own sources or tests."""
    out = []
    bullet_dirs = {os.path.normpath(d) for d in bullet_dirs}
    seen = 0
    for e in entries:
        args = e["arguments"] if "arguments" in e else shlex.split(e["command"])
        if not bullet_dirs & set(include_dirs(args)):
            continue
        seen += 1
        file = os.path.normpath(os.path.join(e.get("directory", ""), e["file"]))
        rel = os.path.relpath(file, root).replace(os.sep, "/")
        if not (under(rel, adapter_dir) or under(rel, "tests/" + adapter_dir)):
            out.append(f"{rel}: compiled with Bullet's include folder; only {adapter_dir}/ and its tests may be")
    if seen == 0:
        out.append("no compile command names Bullet's include folder: the adapter's own sources need it, "
                   "so this check reads the wrong file or the wrong folder")
    return out


def self_test():
    """Each rule against a tree that breaks it once; a tree that breaks none passes."""
    adapter, replay = "engine/bullet", ["engine/replay_file.h"]
    clean = {
        "assembly/a.cpp": '#include <Eigen/Core>\n#include "assembly/b.h"\n',
        "engine/bullet/physics_world.h": '#include "engine/body_state.h"\n',
        "engine/bullet/physics_world.cpp": "#include <btBulletDynamicsCommon.h>\n#include <LinearMath/btVector3.h>\n",
        "engine/simulation.cpp": '#include "engine/bullet/physics_world.h"\n#include <tbb/parallel_for.h>\n',
        "engine/replay_file.cpp": '#include "engine/replay_file.h"\n#include "engine/scenario.h"\n',
        "tests/engine/bullet/t.cpp": "#include <BulletDynamics/Featherstone/btMultiBody.h>\n",
        "tools/render/r.cpp": '#include "engine/replay_file.h"\n#include "tools/render/scene.h"\n',
        "planning/p.cpp": '#include <ompl/base/State.h>\n#include "assembly/fractal.h"\n#include "engine/scenario.h"\n'
                          '#include "engine/random_stream.h"\n#include "planning/q.h"\n',
    }
    planted = {
        "a Bullet header in the engine": ("engine/docking.cpp", "#include <BulletDynamics/Featherstone/btMultiBody.h>\n"),
        "a top-level bt header in tools": ("tools/x.cpp", '#include "btBulletDynamicsCommon.h"\n'),
        "LinearMath with the bullet/ prefix": ("engine/merge.h", "#  include <bullet/LinearMath/btQuaternion.h>\n"),
        "Bullet in the adapter's public header": ("engine/bullet/physics_world.h", "#include <LinearMath/btVector3.h>\n"),
        "an adapter-internal header outside it": ("engine/x.cpp", '#include "engine/bullet/slot_pull_constraint.h"\n'),
        "TBB in assembly": ("assembly/c.cpp", "#include <tbb/parallel_for.h>\n"),
        "OMPL in assembly": ("assembly/c.h", "#include <ompl/base/State.h>\n"),
        "EGL in assembly": ("assembly/c.cpp", "#include <EGL/egl.h>\n"),
        "the engine in assembly": ("assembly/c.cpp", '#include "engine/body_state.h"\n'),
        "an engine header in the adapter": ("engine/bullet/y.cpp", '#include "engine/simulation.h"\n'),
        "the engine in the renderer": ("tools/render/z.cpp", '#include "engine/simulation.h"\n'),
        "the adapter in the renderer's tests": ("tests/tools/render/z_test.cpp", '#include "engine/bullet/physics_world.h"\n'),
        "tools in the renderer": ("tools/render/z.h", '#include "tools/scenario/scenario_loader.h"\n'),
        "the engine in the replay leaf": ("engine/replay_file.cpp", '#include "engine/recorder.h"\n'),
        "the engine in planning": ("planning/p.cpp", '#include "engine/simulation.h"\n'),
        "TBB in planning": ("planning/p.h", "#include <oneapi/tbb/parallel_for.h>\n"),
        "tools in planning": ("planning/p.h", '#include "tools/scenario/scenario_loader.h"\n'),
        "Bullet in planning": ("planning/p.cpp", "#include <btBulletDynamicsCommon.h>\n"),
    }

    def run(files):
        with tempfile.TemporaryDirectory() as root:
            for rel, text in files.items():
                os.makedirs(os.path.dirname(os.path.join(root, rel)), exist_ok=True)
                with open(os.path.join(root, rel), "a") as f:
                    f.write(text)
            return check_includes(root, adapter, replay)

    failures = []
    if got := run(clean):
        failures.append(f"the clean tree fails: {got}")
    for what, (rel, text) in planted.items():
        files = dict(clean)
        files[rel] = files.get(rel, "") + text
        if len(got := run(files)) != 1:
            failures.append(f"{what}: expected one violation, got {got}")
    # The compile commands: Bullet's folder for the adapter is fine, for an engine source it is not.
    root, bullet = "/src", ["/usr/include/bullet"]
    ok = [{"directory": "/b", "file": "/src/engine/bullet/physics_world.cpp",
           "command": "c++ -isystem /usr/include/bullet -c physics_world.cpp"}]
    bad = ok + [{"directory": "/b", "file": "/src/engine/docking.cpp", "command": "c++ -I/usr/include/bullet/ -c docking.cpp"}]
    if got := check_compile_commands(root, ok, bullet, adapter):
        failures.append(f"the adapter's compile fails: {got}")
    if len(check_compile_commands(root, bad, bullet, adapter)) != 1:
        failures.append("an engine source with Bullet's include folder passes")
    if len(check_compile_commands(root, [], bullet, adapter)) != 1:
        failures.append("no Bullet compile at all passes")
    return failures


def option(name):
    for i, a in enumerate(sys.argv):
        if a == name and i + 1 < len(sys.argv):
            return sys.argv[i + 1]
        if a.startswith(name + "="):
            return a[len(name) + 1:]
    sys.exit(f"missing {name}")


def main():
    root = os.path.realpath(sys.argv[1])
    rel_dir = lambda d: os.path.relpath(os.path.realpath(d), root).replace(os.sep, "/")
    adapter_dir = rel_dir(option("--adapter-dir"))
    replay_dir = os.path.realpath(option("--replay-dir"))
    replay_headers = []
    for src in filter(None, option("--replay-sources").split(",")):
        stem = os.path.splitext(os.path.join(replay_dir, src))[0]
        replay_headers.append(rel_dir(stem + ".h"))
    failures = [f"self-test: {f}" for f in self_test()]
    failures += check_includes(root, adapter_dir, replay_headers)
    with open(option("--compile-commands")) as f:
        entries = json.load(f)
    failures += check_compile_commands(root, entries, option("--bullet-includes").split(","), adapter_dir)
    for f in failures:
        print(f)
    print(f"{len(failures)} violations (adapter {adapter_dir}/, replay leaf {', '.join(replay_headers)})")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
