"""Post-processing of sphve H5MD output: channel velocity profiles against the analytic solution."""

import json

import h5py
import numpy as np

from .io.h5md import read_frame
from .state import FLUID
from .validation import analytic


def channel_exact(scene, z, t):
    """Analytic u_x(z, t) of a wall-bounded channel scene (walls normal to z) by linear superposition.

    Start-up Couette from each moving wall (physics.md 8.2) plus body-force Poiseuille (8.1); exact for
    Oldroyd-B because unidirectional channel flow is linear in u.
    """
    fl, dom, walls = scene["fluid"], scene["domain"], scene.get("walls")
    if isinstance(walls, list):  # [[walls]] entries: a channel has exactly one wall pair
        walls = walls[0] if len(walls) == 1 else None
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
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with h5py.File(path, "r") as f:
        scene = json.loads(f["parameters"].attrs["scene_json"])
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
