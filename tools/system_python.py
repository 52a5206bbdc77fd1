"""What the tools' plotting scripts share: the Debian interpreter (re-run under /usr/bin/python3
when numpy or matplotlib is missing), writing a figure that is never half-written, and running
ftasim for its JSON.

Under a Python of its own (pyenv, a virtualenv) the Debian packages are not importable: the
scripts run again under the system's interpreter, which has them once tools/deps.sh has run.
"""

import json
import os
import subprocess
import sys


def require_numpy_and_matplotlib(fail, reexec_flag):
    """Import numpy and matplotlib (Agg), re-executing the calling script under /usr/bin/python3
    once (`reexec_flag` names the environment variable that marks the second run); else fail()."""
    try:
        import numpy  # noqa: F401
        import matplotlib

        matplotlib.use("Agg")
    except ImportError as e:
        system = "/usr/bin/python3"
        if os.path.exists(system) and os.path.realpath(sys.executable) != os.path.realpath(system) \
                and not os.environ.get(reexec_flag):
            os.environ[reexec_flag] = "1"
            os.execv(system, [system, os.path.abspath(sys.argv[0])] + sys.argv[1:])
        fail(f"needs numpy and matplotlib ({e.name} is missing): apt-get install python3-numpy python3-matplotlib")


def save_figure(fig, path, dpi, fail):
    """Save fig as path through a temporary beside it, renamed into place; close it either way.
    fail(message) when the file cannot be written (nothing is left behind)."""
    import matplotlib.pyplot as plt

    tmp = f"{path}.tmp.{os.getpid()}.png"
    try:
        fig.savefig(tmp, dpi=dpi)
        os.replace(tmp, path)
    except OSError as e:
        if os.path.exists(tmp):
            os.remove(tmp)
        fail(f"{path}: cannot write: {e.strerror}")
    finally:
        plt.close(fig)


def ftasim_json(ftasim, args, fail):
    """Run `ftasim ARGS --json` and return its one JSON object; fail(message) with the command,
    its exit status and its one-line error when it does not exit 0."""
    cmd = [ftasim, *map(str, args), "--json"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"{' '.join(cmd)}: exit {r.returncode}: {r.stderr.strip()}")
    return json.loads(r.stdout)
