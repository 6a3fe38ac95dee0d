"""A run's digest: its scene, a thinned copy of the sphere rows the benchmark figures read and the launcher's
measured cost, in one small JSON file that can be committed. docs/benchmarks.md is written again from the
digests when the runs themselves (gigabytes, not committed) are gone (issue 32).

Thinning keeps at most `MAX_ROWS` rows, evenly spaced, the first and the last always: the benchmark
quantities are means over windows of many rows or sign changes of slow trajectories, so a digest gives
them to the digits the page prints (tests/unit/test_digest.py compares it with the full run).
"""

import json
import os

import numpy as np

#: the per-body rows a digest keeps (the benchmark figures' inputs, `paper_figures`)
FIELDS = ("spheres/position", "spheres/velocity", "spheres/angular_velocity")
MAX_ROWS = 400
#: significant digits kept of each value (JSON text)
DIGITS = 7
#: the marker key of a digest file
KIND = "sphve-run-digest"


def thin(n, max_rows=MAX_ROWS):
    """Indices of at most ``max_rows`` of n rows, evenly spaced, first and last included."""
    if n <= max_rows:
        return np.arange(n)
    return np.unique(np.round(np.linspace(0, n - 1, max_rows)).astype(int))


def _rounded(a):
    """Nested lists of ``a`` rounded to `DIGITS` significant digits (through their text)."""
    text = np.vectorize(lambda v: float(f"{v:.{DIGITS}g}"), otypes=[float])
    return text(np.asarray(a, dtype=float)).tolist()


def make(scene, obs, measured=None, max_rows=MAX_ROWS):
    """The digest (a dict) of a run's scene (dict) and per-body rows (`read_observables`), with the
    launcher's ``measured`` cost (or None)."""
    missing = [f for f in FIELDS if f not in obs]
    if missing:
        raise ValueError(f"no {', '.join(missing)} rows in the run (output.bodies_every = 0, or no spheres)")
    k = thin(len(obs["time"]), max_rows)
    return {"kind": KIND, "scene": scene, "measured": measured, "rows": int(len(obs["time"])),
            "kept": int(len(k)), "time": _rounded(obs["time"][k]), "step": [int(s) for s in obs["step"][k]],
            "observables": {f: _rounded(obs[f][k]) for f in FIELDS}}


def write(path, digest):
    """Write ``digest`` to ``path`` (its folder made), atomically."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(digest, f, separators=(",", ":"))
        f.write("\n")
    os.replace(tmp, path)


def is_digest(path):
    """True for a digest file (a .json file that `write` wrote)."""
    if not (str(path).endswith(".json") and os.path.isfile(path)):
        return False
    with open(path) as f:
        head = f.read(64)
    return f'"kind":"{KIND}"' in head


def read(path):
    """(scene, obs, measured) of a digest: obs as `read_observables` gives it, thinned."""
    with open(path) as f:
        d = json.load(f)
    if d.get("kind") != KIND:
        raise ValueError(f"{path}: not a sphve run digest")
    obs = {k: np.asarray(v, dtype=float) for k, v in d["observables"].items()}
    obs["time"] = np.asarray(d["time"], dtype=float)
    obs["step"] = np.asarray(d["step"], dtype=np.int64)
    return d["scene"], obs, d.get("measured")
