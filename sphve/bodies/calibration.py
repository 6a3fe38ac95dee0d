"""The calibrated lubrication (``lubrication.form = "calibrated"``, issue 28): the tables of the effective
cut-off sigma(s/dx) that make SPH plus the shifted law exact, normal (pair and wall squeezes) and tangential
(sigma_t, a sphere sliding along a wall), read from sphve/data/lubrication.json (written by
``scripts/studies/lubrication_calibration.py fit``).

The correction F_exact(s) - F_SPH(s) is the shifted law f(s; sigma(s)): where SPH stops resolving the gap
sigma tends to a constant (a Nguyen & Ladd (2002)-style shift), where SPH resolves it sigma tends to s
(no correction); it is tapered to zero between the table's ``taper_dx`` gaps and never changes sign. The
SPH share depends on the Mach number and on P0 a/(eta U) (the background pressure against the viscous
scale), so each table belongs to one calibrated condition; a scene takes the nearest and is warned when it
lies outside the calibrated range.
"""

import json
import math
import warnings
from collections import namedtuple
from importlib import resources

import numpy as np

#: One geometry's table at the scene's dx: gaps and effective cut-offs (lengths), and the taper's two gaps.
Table = namedtuple("Table", "s sigma taper0 taper1")
#: How far (as a factor) a scene's P0 a/(eta U) or Ma may lie from the calibrated condition without a warning.
RANGE_FACTOR = 2.0


def load():
    """The calibration file's content (a dict: grid, taper, conditions)."""
    return json.loads(resources.files("sphve").joinpath("data/lubrication.json").read_text())


def speed_scale(scene):
    """The velocity scale U of a scene's close approaches: the fastest surface (walls, prescribed motion, the
    Lees-Edwards images; `model.max_surface_speed`), the shear rate times the radius, and the speed at which
    each sphere's external force alone would move it, F / (6 pi eta a)."""
    from ..core.model import max_surface_speed

    u = max_surface_speed(scene)
    eta = scene.fluid.eta
    for sp in scene.spheres:
        u = max(u, float(np.linalg.norm(sp.force)) / (6 * math.pi * eta * sp.radius))
        if scene.shear is not None:
            u = max(u, abs(scene.shear.rate) * sp.radius)
    return u


def conditions(scene):
    """(Ma, P0 a/(eta U)) of a scene, with U = `speed_scale` and a the mean radius; None without motion."""
    u = speed_scale(scene)
    if u <= 0 or not scene.spheres:
        return None
    fl = scene.fluid
    a = float(np.mean([s.radius for s in scene.spheres]))
    p0 = fl.c_s**2 * (fl.rho - fl.rho0)
    return u / fl.c_s, p0 * a / (fl.eta * u)


def _distance(cond, ma, p0):
    return math.hypot(math.log(cond["Ma"] / ma),
                      math.log(max(cond["P0_a_over_eta_U"], 1e-300) / max(p0, 1e-300)))


def tables(scene, data=None):
    """(pair, wall, tangential) `Table` of the scene at its dx, each from the calibrated condition nearest
    to the scene's (in log Ma and log P0 a/(eta U)); tangential (sigma_t, from a sphere sliding along a wall,
    geometry "slide") is None where the file has none (the tangential mode then keeps its shifted cut-off).
    Warns, for a table the scene uses (two spheres; lubricated walls), when the nearest is more than
    `RANGE_FACTOR` away in either."""
    data = load() if data is None else data
    dx = scene.domain.dx
    cond = conditions(scene)
    taper0, taper1 = (t * dx for t in data["taper_dx"])
    used = {"pair": len(scene.spheres) >= 2, "wall": bool(scene.walls) and scene.lubrication.walls}
    used["slide"] = used["pair"] or used["wall"]
    out = []
    for geometry in ("pair", "wall", "slide"):
        rows = [c for c in data["conditions"] if c["geometry"] == geometry]
        if not rows and geometry == "slide":
            out.append(None)
            continue
        if not rows:
            raise ValueError(f"sphve/data/lubrication.json has no {geometry} table")
        best = rows[0] if cond is None else min(rows, key=lambda c: _distance(c, *cond))
        if cond is not None and used[geometry]:
            ma, p0 = cond
            far = (max(best["Ma"] / ma, ma / best["Ma"]) > RANGE_FACTOR
                   or max(best["P0_a_over_eta_U"] / p0, p0 / best["P0_a_over_eta_U"]) > RANGE_FACTOR)
            if far:
                warnings.warn(f"lubrication.form = 'calibrated': this scene's Ma = {ma:.3g}, P0 a/(eta U) "
                              f"= {p0:.3g} lie outside the calibrated conditions of the {geometry} table "
                              f"(nearest Ma = {best['Ma']:.3g}, P0 a/(eta U) = "
                              f"{best['P0_a_over_eta_U']:.3g}; docs/validation.md)", stacklevel=2)
        out.append(Table(np.asarray(best["s_dx"], dtype=np.float64) * dx,
                         np.asarray(best["sigma_dx"], dtype=np.float64) * dx, taper0, taper1))
    return tuple(out)
