"""Post-processing of sphve H5MD output (`sphve post`, `sphve profile`): body trajectories as CSV and plots,
2D slices of Tr(c) or |u| on a plane (the paper's Figs. 4, 6, 7), channel velocity profiles against the
analytic solution."""

import csv
import json
import os

import h5py
import numpy as np

from ..core.state import FLUID
from ..io.h5md import read_frame, read_observables
from ..validation import analytic
from .statistics import block_average


def wall_list(scene):
    """A stored scene's wall pairs as a list: the scene format takes one table (``[walls]``) or an array."""
    walls = scene.get("walls") or []
    return [walls] if isinstance(walls, dict) else list(walls)


def channel_exact(scene, z, t):
    """Analytic u_x(z, t) of a wall-bounded channel scene (walls normal to z) by linear superposition.

    Start-up Couette from each moving wall (physics.md 8.2) plus body-force Poiseuille (8.1); exact for
    Oldroyd-B because unidirectional channel flow is linear in u.
    """
    fl, dom, pairs = scene["fluid"], scene["domain"], wall_list(scene)
    walls = pairs[0] if len(pairs) == 1 else None  # a channel has exactly one wall pair
    if not walls or walls.get("normal", "z") != "z":
        raise ValueError("channel_exact needs a scene with one wall pair, normal to z")
    L = dom["size"][2]
    rho, eta, beta = fl["rho"], fl["eta"], fl.get("beta", 0.0)
    lam = fl.get("relaxation_time", 0.0)
    eta_s, eta_p = (1 - beta) * eta, beta * eta
    u = np.zeros_like(z)
    vl = walls.get("velocity_low", [0, 0, 0])[0]
    vh = walls.get("velocity_high", [0, 0, 0])[0]
    if vh:
        u += analytic.couette_startup(z, t, L, rho, eta_s, eta_p, lam, vh)
    if vl:
        u += analytic.couette_startup(L - z, t, L, rho, eta_s, eta_p, lam, vl)
    g = fl.get("body_force", [0, 0, 0])[0]
    if g:
        u += analytic.poiseuille_startup(z, t, L, rho, eta_s, eta_p, lam, g)
    return u


def profile_plot(path, png, frames=None, nbins=None):
    """Plot the layer-averaged u_x(z) of fluid particles at several snapshots with the analytic curves."""
    plt = _pyplot()
    scene = scene_of(path)
    with h5py.File(path, "r") as f:
        times = f["particles/all/position/time"][:]
    if frames is None:  # early (transient, overshoot) to late (steady) snapshots
        want = [0.025, 0.05, 0.15, 1.0]
        frames = sorted({int(np.argmin(np.abs(times - w * times[-1]))) for w in want} - {0})
    L = scene["domain"]["size"][2]
    nbins = nbins or int(round(L / scene["domain"]["dx"]))
    fig, ax = plt.subplots(figsize=(6, 4.5))
    zz = np.linspace(0, L, 400)
    worst = 0.0
    for k, fr in enumerate(frames):
        d = read_frame(path, fr)
        fluid = d["species"] == FLUID
        z, u = d["position"][fluid, 2], d["velocity"][fluid, 0]
        edges = np.linspace(0, L, nbins + 1)
        idx = np.clip(np.digitize(z, edges) - 1, 0, nbins - 1)
        zc = np.bincount(idx, z, nbins) / np.maximum(np.bincount(idx, minlength=nbins), 1)
        uc = np.bincount(idx, u, nbins) / np.maximum(np.bincount(idx, minlength=nbins), 1)
        col = f"C{k}"
        ax.plot(zz, channel_exact(scene, zz, d["time"]), "-", color=col, lw=1)
        ax.plot(zc, uc, "o", color=col, ms=4, label=f"t = {d['time']:.3g}")
        worst = max(worst, float(np.max(np.abs(u - channel_exact(scene, z, d["time"])))))
    ax.set_xlabel("z")
    ax.set_ylabel("u_x")
    res = f"L/dx = {L / scene['domain']['dx']:.0f}"
    ax.set_title(f"{scene.get('name', '')} ({res}): SPH (dots) vs analytic (lines)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return worst


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def scene_of(path):
    """The resolved scene (a dict) stored in an sphve H5MD file."""
    with h5py.File(path, "r") as f:
        return json.loads(f["parameters"].attrs["scene_json"])


def bodies_file_of(path):
    """The per-body file of a run given its particle file or the per-body file itself."""
    with h5py.File(path, "r") as f:
        if "observables" in f and "particles" not in f:
            return path
    name = scene_of(path).get("output", {}).get("bodies_file", "bodies.h5")
    return os.path.join(os.path.dirname(path), name)


SPHERE_COLUMNS = (("position", "x y z"), ("velocity", "vx vy vz"), ("angular_velocity", "wx wy wz"),
                  ("orientation", "q0 q1 q2 q3"), ("force", "fx fy fz"), ("torque", "tx ty tz"))


def bodies_csv(path, out_csv):
    """Write every row of the per-body file as CSV: one line per row and sphere (step, time, sphere,
    position, velocity, angular velocity, orientation, force, torque), or per row only (diagnostics and
    wall forces) without spheres. Returns the number of lines written."""
    obs = read_observables(bodies_file_of(path))
    if not obs:
        raise ValueError(f"{path}: no per-body rows (output.bodies_every = 0?)")
    scalars = [k for k in ("kinetic_energy", "max_density_error", "min_conformation_eigenvalue", "dt")
               if k in obs]
    walls = obs.get("walls/force")
    n_sph = obs["spheres/position"].shape[1] if "spheres/position" in obs else 0
    header = ["step", "time"] + scalars
    if walls is not None:
        header += [f"wall{b}_f{a}" for b in range(walls.shape[1]) for a in "xyz"]
    if n_sph:
        header += ["sphere"] + [c for _, cols in SPHERE_COLUMNS for c in cols.split()]
    lines = 0
    with open(out_csv, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for r in range(len(obs["step"])):
            base = [int(obs["step"][r]), repr(float(obs["time"][r]))]
            base += [repr(float(obs[k][r])) for k in scalars]
            if walls is not None:
                base += [repr(float(v)) for v in walls[r].ravel()]
            if not n_sph:
                w.writerow(base)
                lines += 1
            for k in range(n_sph):
                vals = [v for name, _ in SPHERE_COLUMNS for v in obs[f"spheres/{name}"][r, k]]
                w.writerow(base + [k] + [repr(float(v)) for v in vals])
                lines += 1
    return lines


def trajectory_plot(path, png, plane="xz"):
    """Plot each sphere's centre in a plane (default x-z: flow and gradient of the shear scenes) and its
    height against time. Returns the number of spheres plotted."""
    obs = read_observables(bodies_file_of(path))
    if "spheres/position" not in obs:
        raise ValueError(f"{path}: the run has no spheres to plot")
    pos, t = obs["spheres/position"], obs["time"]
    a, b = ("xyz".index(plane[0]), "xyz".index(plane[1]))
    plt = _pyplot()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4.2))
    for k in range(pos.shape[1]):
        ax.plot(pos[:, k, a], pos[:, k, b], "-", lw=1, label=f"sphere {k}" if pos.shape[1] <= 10 else None)
        ax.plot(pos[0, k, a], pos[0, k, b], "o", ms=3, color="k")
        bx.plot(t, pos[:, k, b], "-", lw=1)
    ax.set_xlabel(plane[0])
    ax.set_ylabel(plane[1])
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("sphere centres (dots: start)")
    bx.set_xlabel("t")
    bx.set_ylabel(plane[1])
    bx.set_title(f"{plane[1]} of each sphere")
    if pos.shape[1] <= 10:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return pos.shape[1]


def parse_plane(text, box_lo, box_hi):
    """``"y=0.5"`` -> (axis 1, 0.5); ``"y"`` -> the mid-plane along y."""
    axis_name, _, value = text.partition("=")
    axis_name = axis_name.strip().lower()
    if axis_name not in ("x", "y", "z"):
        raise ValueError(f"--plane {text!r}: expected AXIS or AXIS=VALUE with AXIS one of x, y, z")
    axis = "xyz".index(axis_name)
    if not value.strip():
        return axis, 0.5 * (box_lo[axis] + box_hi[axis])
    try:
        return axis, float(value)
    except ValueError:
        raise ValueError(f"--plane {text!r}: {value!r} is not a number") from None


def lattice_plane(coords, value, dx):
    """The lattice plane nearest ``value`` of particle coordinates ``coords`` along one axis, planes dx apart:
    their offset is the circular mean of the coordinates modulo dx (robust to small displacements)."""
    phase = np.exp(2j * np.pi * np.asarray(coords, dtype=float) / dx)
    offset = float(np.angle(phase.mean())) / (2 * np.pi) * dx
    return offset + round((value - offset) / dx) * dx


def slice_plot(path, png, field="auto", plane="y", frame=-1):
    """A 2D map of Tr(c) (``trc``) or the speed |u| (``speed``) of the fluid particles within dx/2 of a
    plane (the lattice plane nearest the one asked, `lattice_plane`), averaged on the dx lattice of the plane,
    at one frame; solid particles in grey. Returns (field, time, min, max, plane used as "y = 3.9")."""
    scene = scene_of(path)
    dx = scene["domain"]["dx"]
    with h5py.File(path, "r") as f:
        part = f["particles/all"]
        lo = part["box/offset"][()]
        hi = lo + part["box/edges/value"][frame]
        have = set(part)
    if field == "auto":
        field = "trc" if "conformation_trace" in have else "speed"
    need = {"trc": "conformation_trace", "speed": "velocity"}
    if field not in need:
        raise ValueError(f"--field {field!r}: expected trc, speed or auto")
    if need[field] not in have:
        raise ValueError(f"{path}: the file has no {need[field]!r} element for --field {field}")
    axis, value = parse_plane(plane, lo, hi)
    d = read_frame(path, frame, ("position", "id", "species", need[field]))
    x = d["position"]
    fluid_x = x[d["species"] == FLUID, axis]
    value = lattice_plane(fluid_x if len(fluid_x) else x[:, axis], value, dx)
    near = np.abs(x[:, axis] - value) <= 0.5 * dx
    if not near.any():
        raise ValueError(f"--plane {plane!r}: no particle within dx/2 of it (box {lo} to {hi})")
    ia, ib = [k for k in range(3) if k != axis]
    fluid = near & (d["species"] == FLUID)
    vals = d["conformation_trace"] if field == "trc" else np.linalg.norm(d["velocity"], axis=1)
    na = max(1, int(round((hi[ia] - lo[ia]) / dx)))
    nb = max(1, int(round((hi[ib] - lo[ib]) / dx)))
    ea, eb = np.linspace(lo[ia], hi[ia], na + 1), np.linspace(lo[ib], hi[ib], nb + 1)
    s, _, _ = np.histogram2d(x[fluid, ia], x[fluid, ib], bins=(ea, eb), weights=vals[fluid])
    n, _, _ = np.histogram2d(x[fluid, ia], x[fluid, ib], bins=(ea, eb))
    img = np.where(n > 0, s / np.maximum(n, 1), np.nan)
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 7 * (hi[ib] - lo[ib]) / max(hi[ia] - lo[ia], 1e-12) * 0.8 + 1.2))
    mesh = ax.pcolormesh(ea, eb, img.T, shading="flat", cmap="viridis")
    solid = near & (d["species"] != FLUID)
    ax.plot(x[solid, ia], x[solid, ib], "s", ms=1.5, color="0.6", ls="none")
    label = "Tr(c)" if field == "trc" else "|u|"
    fig.colorbar(mesh, ax=ax, label=label, shrink=0.8)
    names = "xyz"
    ax.set_xlabel(names[ia])
    ax.set_ylabel(names[ib])
    ax.set_aspect("equal")
    ax.set_title(f"{scene.get('name', '')}: {label} on {names[axis]} = {value:.4g}, t = {d['time']:.4g}")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    ok = vals[fluid]
    return field, d["time"], float(ok.min()), float(ok.max()), f"{names[axis]} = {value:.4g}"


def rheology(path, blocks=5, skip=0.5):
    """The bulk rheometer of a Lees-Edwards run (its per-body rows' stress/total): time, eta_r = sigma_zx /
    (rate eta), N1 = sigma_xx - sigma_zz and N2 = sigma_zz - sigma_yy per row, with running averages, and
    for each the mean and standard error of ``blocks`` block averages over the rows after the first
    ``skip`` fraction of the run. Raises ValueError for a run without stress rows."""
    obs = read_observables(bodies_file_of(path))
    if "stress/total" not in obs:
        raise ValueError(f"{path}: no stress rows (only Lees-Edwards scenes with output.bodies_every > 0 "
                         "write them)")
    scene = scene_of(path)
    rate = float(scene["shear"]["rate"])
    eta = float(scene["fluid"]["eta"])
    s = obs["stress/total"]
    t = obs["time"]
    series = {"eta_r": s[:, 2, 0] / (rate * eta), "N1": s[:, 0, 0] - s[:, 2, 2],
              "N2": s[:, 2, 2] - s[:, 1, 1]}
    first = int(np.ceil(skip * len(t)))
    out = {"time": t, "rate": rate, "eta": eta, "from_time": float(t[first]) if first < len(t) else None}
    for name, y in series.items():
        run = np.cumsum(y) / np.arange(1, len(y) + 1)
        mean, err = block_average(y[first:], blocks)
        out[name] = {"values": y, "running": run, "mean": mean, "error": err,
                     "blocks": min(blocks, len(y) - first)}
    return out


def rheology_plot(path, png, blocks=5, skip=0.5):
    """eta_r(t), N1(t), N2(t) of a Lees-Edwards run with running averages and the block-averaged mean +-
    its standard error (`rheology`); returns the `rheology` summary."""
    r = rheology(path, blocks, skip)
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    t = r["time"]
    labels = {"eta_r": "eta_r = sigma_zx / (rate eta)", "N1": "N1 = sigma_xx - sigma_zz",
              "N2": "N2 = sigma_zz - sigma_yy"}
    for ax, name in zip(axes, ("eta_r", "N1", "N2"), strict=True):
        q = r[name]
        ax.plot(t, q["values"], lw=0.8, alpha=0.6, label="per row")
        ax.plot(t, q["running"], lw=1.5, label="running average")
        if r["from_time"] is not None:
            ax.errorbar([0.5 * (r["from_time"] + t[-1])], [q["mean"]], yerr=[q["error"]], fmt="o", color="k",
                        capsize=4, label=f"{q['blocks']} block averages: {q['mean']:.4g} +- {q['error']:.2g}")
        ax.set_xlabel("t")
        ax.set_title(labels[name], fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return r
