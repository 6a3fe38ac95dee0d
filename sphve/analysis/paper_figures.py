"""The paper's four benchmarks from run output (`sphve post --benchmark`): the quantity each figure of the
paper shows, measured from the per-body file of each run, and the figure drawn with the literature data
of sphve/data/literature next to it.

* rotation (Fig. 2): Omega_y/(gamma/2) against De = lambda gamma, one point per run;
* migration (Figs. 3-4): (z - z_c)/a against gamma t, one curve per start;
* pair (Figs. 5, 8): sphere 1 relative to sphere 2, (x1 - x2, z1 - z2)/2a, one curve per run;
* sedimentation (Fig. 9): the sphere centres (x-z) at the paper's times scaled by the fall height.
"""

import csv
import glob
import json
import math
import os
from importlib import resources

import h5py
import numpy as np

from ..core.geometry import minimum_image
from ..io.h5md import read_observables
from ..run import logs
from . import digest
from .post import _pyplot, scene_of, wall_list

BENCHMARKS = ("rotation", "migration", "pair", "sedimentation")
#: the paper's Fig. 9 snapshot times and the fall height of its top spheres (64a box, 3.2a grid: 64 - 1.6 - 1)
PAPER_SEDIMENTATION_TIMES = (31.0, 52.0, 73.0, 94.0)
PAPER_FALL = 61.4


def run_dir(path):
    """The run folder of a path: the folder itself, or the folder holding a file of the run."""
    return os.path.normpath(path) if os.path.isdir(path) else os.path.dirname(os.path.abspath(path))


def run_name(path):
    """The name of the run in ``path`` in the rows: its folder's name (``runs/x/`` and ``runs/x`` alike), or
    a digest's file name without .json."""
    if digest.is_digest(path):
        return os.path.basename(path)[:-len(".json")]
    return os.path.basename(os.path.abspath(run_dir(path)))


def why_not_run(path):
    """Why ``path`` holds no sphve run (a string), or None when it does (an .h5 file with the scene)."""
    if not os.path.exists(path):
        return "no such file or folder"
    if digest.is_digest(path):
        return None
    try:
        scene_of_run(path)
    except OSError as exc:  # an .h5 file that HDF5 cannot open
        return f"no sphve run in it ({exc})"
    except (ValueError, KeyError):
        return "no sphve run in it (no .h5 file with the scene)"
    return None


def scene_of_run(path):
    """The resolved scene (dict) of the run in ``path``: from its particle file (post.scene_of), else from
    its checkpoint; or a digest's (`digest`)."""
    if digest.is_digest(path):
        return digest.read(path)[0]
    d = run_dir(path)
    for name in sorted(glob.glob(os.path.join(d, "*.h5"))):
        with h5py.File(name, "r") as f:
            in_particles = "parameters" in f and "scene_json" in f["parameters"].attrs
            in_checkpoint = "scene_json" in f.attrs
        if in_particles:
            return scene_of(name)
        if in_checkpoint:
            with h5py.File(name, "r") as f:
                return json.loads(f.attrs["scene_json"])
    raise ValueError(f"{path}: no sphve particle file or checkpoint with the scene in {d}")


def case_table(table, root="."):
    """(NAME, scene overrides) of each case line of ROOT/jobs/sweeps/TABLE.txt (ROOT: the checkout):
    the line's `--set KEY=VALUE` and `--t-end T` arguments as overrides; anything else is refused.
    The line is split on whitespace with no quote removal, as the launchers' unquoted ``$args`` are, so
    a TOML string is written with its quotes (``--set walls=[{normal='z'}]``) and a value holds no space."""
    out = []
    for line in open(os.path.join(root, "jobs", "sweeps", f"{table}.txt")):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        words = line.split()
        ov, it = [], iter(words[1:])
        for w in it:
            if w == "--set":
                ov.append(next(it))
            elif w == "--t-end":
                ov.append(f"time.t_end={next(it)}")
            else:
                raise ValueError(f"jobs/sweeps/{table}.txt, case {words[0]}: unexpected argument {w!r}")
        out.append((words[0], ov))
    return out


def run_bodies(path):
    """The per-body rows of the run in ``path`` (read_observables of its bodies file, or a digest's)."""
    if digest.is_digest(path):
        scene, obs, _ = digest.read(path)
        return scene, obs
    scene = scene_of_run(path)
    name = os.path.join(run_dir(path), scene.get("output", {}).get("bodies_file", "bodies.h5"))
    obs = read_observables(name)
    if "spheres/position" not in obs:
        raise ValueError(f"{name}: no sphere rows (output.bodies_every = 0, or a scene without spheres)")
    return scene, obs


def shear_rate(scene):
    """gamma = (V_high - V_low)/H of a scene's single wall pair normal to z (x velocities)."""
    walls = (wall_list(scene) or [None])[0]
    if not walls or walls.get("normal", "z") != "z":
        raise ValueError(f"scene {scene.get('name')!r}: needs one wall pair normal to z for a shear rate")
    return (walls["velocity_high"][0] - walls["velocity_low"][0]) / scene["domain"]["size"][2]


def literature(name):
    """Rows of sphve/data/literature/NAME.csv as dicts (numbers as floats where they parse)."""
    text = resources.files("sphve").joinpath("data", "literature", f"{name}.csv").read_text()
    rows = []
    for row in csv.DictReader(line for line in text.splitlines() if not line.startswith("#")):
        out = {}
        for k, v in row.items():
            try:
                out[k] = float(v)
            except ValueError:
                out[k] = v
        rows.append(out)
    return rows


def window_means(t, y, w):
    """Mean of y over the last window w of t, and over the window before it (nan if t spans less than 2w)."""
    t, y = np.asarray(t), np.asarray(y)
    last = t > t[-1] - w
    before = (t > t[-1] - 2 * w) & ~last
    return float(y[last].mean()), (float(y[before].mean()) if t[0] <= t[-1] - 2 * w else math.nan)


def rotation_point(path):
    """Omega_y/(gamma/2) of one run: the mean over the last max(lambda, 2/gamma) (two strain units average
    out the +-1.5% lattice ripple of the rotating shell at a/dx = 4), and the mean over the window before
    it (``earlier``: how steady the value is)."""
    scene, obs = run_bodies(path)
    gamma = shear_rate(scene)
    fl = scene["fluid"]
    lam = fl.get("relaxation_time", 0.0) if fl.get("beta", 0.0) > 0 else 0.0
    t = obs["time"]
    ratio = obs["spheres/angular_velocity"][:, 0, 1] / (0.5 * gamma)
    w = max(lam, 2.0 / abs(gamma))
    value, earlier = window_means(t, ratio, w)
    return {"run": run_name(path), "De": lam * gamma, "beta": fl.get("beta", 0.0),
            "a/dx": scene["spheres"][0]["radius"] / scene["domain"]["dx"], "t_end": float(t[-1]), "window": w,
            "omega_ratio": value, "earlier": earlier}


#: benchmark B's common strain window (gamma t) for the drift of runs at different Re: after the start-up
#: transient (gamma t < 2-5), to the end of the small runs
DRIFT_WINDOW = (10.0, 60.0)


def migration_curve(path):
    """(gamma t, (z - z_c)/a) of the first sphere of one run, with the start and the drift summary."""
    scene, obs = run_bodies(path)
    gamma = shear_rate(scene)
    zc = 0.5 * scene["domain"]["size"][2]
    a = scene["spheres"][0]["radius"]
    z = (obs["spheres/position"][:, 0, 2] - zc) / a
    strain = gamma * obs["time"]
    k = max(1, len(z) // 5)
    rate = float((z[-1] - z[-k - 1]) / (strain[-1] - strain[-k - 1])) if len(z) > k else math.nan
    lo, hi = DRIFT_WINDOW
    inside = (strain >= lo) & (strain <= hi)
    window = (float(np.polyfit(strain[inside], z[inside], 1)[0])
              if strain[-1] >= hi - 1e-6 and inside.sum() >= 3 else None)
    fluid = scene["fluid"]
    return {"run": run_name(path), "start": float(z[0]), "end": float(z[-1]),
            "strain_end": float(strain[-1]), "drift_per_strain_last_fifth": rate,
            "drift_per_strain_window": window,
            "De": fluid.get("relaxation_time", 0.0) * gamma,
            "Re": fluid.get("rho", 1.0) * gamma * a * a / fluid["eta"],
            "period": [float(v) / a for v in scene["domain"]["size"][:2]],
            "a_dx": a / scene["domain"]["dx"]}, strain, z


def extrapolate_in_re(rows):
    """Benchmark B's deciding fit: for each start run at two or more Re in one box (the same periods in units
    of a) at one resolution (a/dx) to the same strain, the drift per strain over `DRIFT_WINDOW` (a
    least-squares slope, the same strains for every run; the last fifth where a run lacks it) against Re,
    and a least-squares line in Re through all of them extrapolated to Re = 0 (inertial migration, Ho &
    Leal 1974, is O(Re) against the elastic one), with its largest residual: a residual above the drifts'
    differences says the runs do not follow the line. One dict per such start."""
    out = []
    by_start = {}
    for r in rows:
        key = (round(r["start"], 2), round(r["strain_end"], 1), r["De"], tuple(r["period"]),
               round(r.get("a_dx", 3.0), 3))
        by_start.setdefault(key, []).append(r)
    for (start, strain_end, _, _, _), group in sorted(by_start.items()):
        group = sorted(group, key=lambda r: r["Re"])
        re = np.array([g["Re"] for g in group])
        if len(group) < 2 or np.ptp(re) <= 1e-6 * re.max():
            continue
        field = ("drift_per_strain_window" if all(g.get("drift_per_strain_window") is not None for g in group)
                 else "drift_per_strain_last_fifth")
        drift = np.array([g[field] for g in group])
        slope, icpt = np.polyfit(re, drift, 1)
        out.append({"start": start, "strain_end": strain_end, "runs": [g["run"] for g in group],
                    "Re": list(re), "drift": list(drift), "measure": field,
                    "drift_at_re0": float(icpt), "slope_per_re": float(slope),
                    "max_residual": float(np.abs(drift - (icpt + slope * re)).max())})
    return out


#: a pair closer than this gap (in units of a) at the end of a run is still a touching doublet
DOUBLET_GAP = 0.05


def classify_pair(X, Z, gap_end=np.inf):
    """The outcome of a relative trajectory (X, Z) = (x1 - x2, z1 - z2)/2a with the final gap ``gap_end``/a:
    ``tumbling`` (both change sign: the pair has turned as a doublet past the flow direction, the
    kissing-tumbling of the paper's Fig. 6), ``doublet`` (X has changed sign but the spheres still touch,
    gap < DOUBLET_GAP: a kissing pair turning towards the flow direction, tumbling or passing not decided
    yet), ``passing`` (X changes sign, Z keeps its sign, the spheres apart), ``swapping`` (Z changes sign,
    X does not: the spheres exchange streamlines and turn back, the reversing trajectories of confined
    shear), ``returning`` (|X| grows again by more than 0.05 with neither sign changed) or ``approaching``
    (none of them yet)."""
    X, Z = np.asarray(X), np.asarray(Z)
    x_flip = bool(np.any(np.sign(X) != np.sign(X[0])))
    z_flip = bool(np.any(np.sign(Z) != np.sign(Z[0])))
    if x_flip and z_flip:
        return "tumbling"
    if z_flip:
        return "swapping"
    if x_flip:
        return "doublet" if gap_end < DOUBLET_GAP else "passing"
    if np.abs(X).min() < np.abs(X[-1]) - 0.05:
        return "returning"
    return "approaching"


def pair_curve(path):
    """Sphere 1 relative to sphere 2 of one run, (x1 - x2, z1 - z2)/2a with x taken at the minimum image, and
    its outcome (classify_pair) and the lateral offset once sphere 1 is as far past sphere 2 as it started
    before it (``zt_mirror``: below ``zt_start`` is an inward shift, fore-aft symmetry keeps it equal)."""
    scene, obs = run_bodies(path)
    pos = obs["spheres/position"]
    if pos.shape[1] != 2:
        raise ValueError(f"{path}: the pair benchmark needs two spheres, the run has {pos.shape[1]}")
    a = scene["spheres"][0]["radius"]
    L = scene["domain"]["size"][0]
    dxr = pos[:, 0, 0] - pos[:, 1, 0]
    dxr = np.unwrap(dxr * (2 * np.pi / L)) * (L / (2 * np.pi))  # continuous in time across the x period
    dzr = pos[:, 0, 2] - pos[:, 1, 2]
    X, Z = dxr / (2 * a), dzr / (2 * a)
    d = minimum_image(np.stack([dxr, np.zeros_like(dxr), dzr], axis=-1), [L, 1.0, 1.0], [True, False, False])
    sep = np.linalg.norm(d, axis=-1) - 2 * a  # the gap at the minimum image (walls along z)
    outcome = classify_pair(X, Z, sep[-1] / a)
    fl = scene["fluid"]
    rep = scene.get("repulsion", {})
    crossed = np.nonzero(np.sign(X) != np.sign(X[0]))[0]
    after = np.nonzero((np.sign(X) != np.sign(X[0])) & (np.abs(X) >= abs(X[0])))[0]
    return {"run": run_name(path), "zt_start": float(Z[0]), "zt_end": float(Z[-1]),
            "zt_mirror": float(Z[after[0]]) if len(after) else math.nan,
            "outcome": outcome, "min_gap_over_a": float(sep.min() / a), "gap_end_over_a": float(sep[-1] / a),
            "strain_cross": float(shear_rate(scene) * obs["time"][crossed[0]]) if len(crossed) else math.nan,
            "strain_end": float(shear_rate(scene) * obs["time"][-1]),
            "De": fl.get("relaxation_time", 0.0) * shear_rate(scene) if fl.get("beta", 0.0) > 0 else 0.0,
            "F_rep": rep.get("force", 0.0), "tau": rep.get("tau", 0.0)}, X, Z


def sedimentation_summary(path):
    """Heights of the spheres over time: mean and lowest/highest centre, the number settled (speed below a
    tenth of the isolated Stokes velocity V_s = F/(6 pi eta a)), and the snapshot times scaled from the
    paper's by the fall height of the top spheres."""
    scene, obs = run_bodies(path)
    sph = scene["spheres"]
    a = sph[0]["radius"]
    F = abs(sph[0].get("force", [0, 0, 0])[2])
    vs = F / (6 * math.pi * scene["fluid"]["eta"] * a)
    z = obs["spheres/position"][:, :, 2]
    v = np.linalg.norm(obs["spheres/velocity"], axis=2)
    t = obs["time"]
    settled = ((v < 0.1 * vs) & (t[:, None] > 1.0)).sum(axis=1)
    fall = max(s["centre"][2] for s in sph) - a
    times = [tp * fall / PAPER_FALL for tp in PAPER_SEDIMENTATION_TIMES]
    rep = scene.get("repulsion", {})
    centre = np.asarray(scene["domain"]["size"][:2], dtype=float) / 2
    inner = inner_column(obs["spheres/position"][0, :, :2], centre, a)
    snaps = []
    for ts in times:
        if ts > t[-1] + 0.5:
            break
        k = int(np.argmin(np.abs(t - ts)))
        snaps.append({"t": float(t[k]), "mean_height": float(z[k].mean()),
                      "height_std": float(z[k].std() / a),
                      "highway": highway_index(z[0] - z[k], inner), "settled": int(settled[k])})
    half = t >= 0.5 * t[-1]  # the settling speed over the second half of the run, over V_s
    v_settle = float(-obs["spheres/velocity"][half, :, 2].mean() / vs) if half.any() else float("nan")
    walls = "".join(w["normal"] for w in wall_list(scene))
    return {"run": run_name(path), "n_spheres": len(sph), "a": a, "box": list(scene["domain"]["size"]),
            "walls": walls, "V_s": vs,
            "v_settle_over_V_s": v_settle,
            "F_rep": rep.get("force", 0.0), "tau": rep.get("tau", 0.0), "t_end": float(t[-1]),
            "mean_height_start": float(z[0].mean()), "mean_height_end": float(z[-1].mean()),
            "settled_end": int(settled[-1]), "snapshot_times": times, "snapshots": snaps}, t, z, settled


def haberman_sayre(lam):
    """U/U_s of a sphere settling on the axis of a long cylinder, a/R = lam (Haberman & Sayre 1958, the
    creeping-flow wall factor K; U/U_s = 1/K: 0.595 at lam = 0.2). Brackets a square duct of side L between
    the inscribed (R = L/2) and the area-equivalent (R = L/sqrt(pi)) radii."""
    num = 1 - 0.75857 * lam**5
    den = 1 - 2.1050 * lam + 2.0865 * lam**3 - 1.7068 * lam**5 + 0.72603 * lam**6
    return den / num


def inner_column(xy, centre, a):
    """Mask of the spheres that start nearest the box's vertical axis (within a/4 of the nearest one): the
    central column of an odd grid, the inner ring of an even one; where the paper sees its 'highway'."""
    r = np.linalg.norm(np.asarray(xy) - centre, axis=1)
    return r <= r.min() + 0.25 * a


def highway_index(drop, inner):
    """Mean fall of the inner column over the mean fall of all spheres: 1 for uniform settling, above 1
    where the middle of the channel falls faster (the paper's tau = 20 'highway'); nan before any fall."""
    drop = np.asarray(drop, dtype=float)
    total = drop.mean()
    return float(drop[inner].mean() / total) if total > 1e-12 else float("nan")


def _save(plt, fig, ax, png, xlabel, ylabel, title):
    """Label a one-panel figure, add its legend, and write it."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)


def rotation_figure(paths, png):
    """Omega/(gamma/2) against De (one marker per beta and resolution) over the literature bands."""
    rows = sorted((rotation_point(p) for p in paths), key=lambda r: (r["beta"], r["a/dx"], r["De"]))
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for k, lit in enumerate(literature("rotation")):
        ax.plot([lit["Wi"]] * 2, [lit["low"], lit["high"]], "-", color="0.7", lw=6, solid_capstyle="butt",
                label="literature range (physics.md 9.2, memory-grade)" if k == 0 else None)
    newt = [r for r in rows if r["beta"] == 0]
    for r in newt:
        ax.plot(0, r["omega_ratio"], "k*", ms=10, label=f"Newtonian (a/dx = {r['a/dx']:g})")
    groups = sorted({(r["beta"], r["a/dx"]) for r in rows if r["beta"] > 0})
    for k, (beta, res) in enumerate(groups):
        g = [r for r in rows if (r["beta"], r["a/dx"]) == (beta, res)]
        label = f"sphve, beta = {beta:g}, a/dx = {res:g}"
        if len(g) == 1:  # a single point (e.g. the second resolution at De = 1)
            ax.plot(g[0]["De"], g[0]["omega_ratio"], "s", color=f"C{k}", mfc="none", label=label)
            continue
        start = [(0.0, newt[0]["omega_ratio"])] if newt else []  # the curve starts at the Newtonian limit
        x, y = zip(*(start + [(r["De"], r["omega_ratio"]) for r in g]), strict=True)
        ax.plot(x, y, "o-", color=f"C{k}", label=label)
    ax.axhline(1.0, color="k", lw=0.6, ls=":")
    _save(plt, fig, ax, png, "De = lambda gamma", "Omega_y / (gamma/2)",
          "Benchmark A: sphere rotation in Oldroyd-B shear (cf. the paper's Fig. 2)")
    return rows


def migration_figure(paths, png):
    """(z - z_c)/a against gamma t for each start, with the walls' contact positions."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    rows = []
    for k, p in enumerate(sorted(paths)):
        row, strain, z = migration_curve(p)
        rows.append(row)
        label = f"start {row['start']:.2g} a, Re {row['Re']:.2g} ({row['run']})"
        ax.plot(strain, z, "-", color=f"C{k}", label=label)
    scene = scene_of_run(paths[0])
    contact = 0.5 * scene["domain"]["size"][2] / scene["spheres"][0]["radius"] - 1
    ax.axhline(contact, color="k", lw=0.8, ls="--", label="contact with the wall")
    ax.axhline(0, color="k", lw=0.6, ls=":")
    _save(plt, fig, ax, png, "gamma t", "(z - z_c) / a",
          "Benchmark B: lateral migration in Oldroyd-B Couette flow (cf. Figs. 3-4)")
    return rows


def pair_figure(paths, png):
    """Relative trajectories (x1 - x2, z1 - z2)/2a: no repulsion (left), with repulsion (right)."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), sharey=True)
    curves = [pair_curve(p) for p in sorted(paths)]
    labels = []
    for row, _, _ in curves:
        if row["F_rep"] > 0:
            labels.append(f"F_rep = {row['F_rep']:g}, tau = {row['tau']:g}")
        else:
            labels.append(f"z~ = {row['zt_start']:.3g}" + (" Newtonian" if row["De"] == 0 else ""))
    rows = [row for row, _, _ in curves]
    panel = [1 if row["F_rep"] > 0 else 0 for row in rows]
    seen = [0, 0]  # colours counted per panel, so that no two curves of one panel share one
    for (row, X, Z), label, i in zip(curves, labels, panel, strict=True):
        if labels.count(label) > 1:  # the same start in another box or resolution: name the run
            label = f"{label} ({row['run']})"
        j, n = seen[i], panel.count(i)
        seen[i] += 1
        colour = f"C{j}" if n <= 10 else plt.cm.tab20(j % 20)
        axes[i].plot(X, Z, "--" if row["De"] == 0 else "-", color=colour, lw=1.2,
                     label=f"{label}: {row['outcome']}")
    th = [r for r in literature("pair") if r["quantity"] == "tumbling_threshold_zt"]
    titles = ("hydrodynamic only (cf. Fig. 5)", "with the repulsion of Eq. 9 (cf. Fig. 8)")
    for ax, title in zip(axes, titles, strict=True):
        ax.axvline(0, color="k", lw=0.5, ls=":")
        ax.axhline(0, color="k", lw=0.5, ls=":")
        ax.set_xlabel("(x1 - x2) / 2a")
        ax.set_title(title, fontsize=10)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    for r in th:
        axes[0].axhspan(r["low"], r["high"], color="0.85", zorder=0)
    axes[0].set_ylabel("(z1 - z2) / 2a")
    fig.suptitle("Benchmark C: two spheres in Oldroyd-B shear, sphere 1 relative to sphere 2 "
                 "(grey: the paper's tumbling threshold)", fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return rows


def sedimentation_figure(paths, png):
    """Sphere centres in the x-z plane at the paper's snapshot times (scaled), one row per run; the colour is
    the depth y (viridis: dark at y = 0)."""
    plt = _pyplot()
    paths = sorted(paths)
    fig, axes = plt.subplots(len(paths), 5, figsize=(11, 4.2 * len(paths)), squeeze=False)
    rows = []
    for i, p in enumerate(paths):
        row, t, z, settled = sedimentation_summary(p)
        rows.append(row)
        scene, obs = run_bodies(p)
        L = scene["domain"]["size"]
        a = scene["spheres"][0]["radius"]
        pos = obs["spheres/position"]
        last = None
        for j, ts in enumerate([0.0] + row["snapshot_times"]):
            k = int(np.argmin(np.abs(t - ts)))
            ax = axes[i, j]
            if k == last:  # a run that ended before this snapshot: its last frame is drawn once
                ax.axis("off")
                continue
            last = k
            for c in sorted(pos[k], key=lambda c: -c[1]):  # the nearest (small y) drawn last, on top
                ax.add_patch(plt.Circle((c[0], c[2]), a, color=plt.cm.viridis(c[1] / L[1]), alpha=0.8))
            ax.set_xlim(0, L[0])
            ax.set_ylim(0, L[2])
            ax.set_aspect("equal")
            ax.set_title(f"{row['run']}: t = {t[k]:.3g}" + ("" if abs(t[k] - ts) < 0.5 else " (last)"),
                         fontsize=8)
            ax.tick_params(labelsize=7)
    fig.suptitle("Benchmark D: sedimentation in a closed Oldroyd-B box, x-z projection "
                 "(cf. Fig. 9; the paper's t = 31, 52, 73, 94 scaled by the fall height)", fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return rows


FIGURES = {"rotation": rotation_figure, "migration": migration_figure, "pair": pair_figure,
           "sedimentation": sedimentation_figure}


def benchmark_figure(bench, paths, png):
    """Draw ``bench``'s figure from the runs in ``paths`` (folders or files of runs); returns the rows."""
    if bench not in FIGURES:
        raise ValueError(f"--benchmark {bench!r}: expected one of {', '.join(BENCHMARKS)}")
    if not paths:
        raise ValueError(f"--benchmark {bench}: no runs given")
    runs = []
    for p in paths:
        why = why_not_run(p)
        if why is None:
            runs.append(p)
        else:
            logs.get().info(f"sphve post --benchmark {bench}: skipped {p}: {why}")
    if not runs:
        more = f" and {len(paths) - 1} more" if len(paths) > 1 else ""
        raise ValueError(f"no sphve run (an .h5 file with the scene) in {paths[0]}{more}")
    return FIGURES[bench](runs, png)
