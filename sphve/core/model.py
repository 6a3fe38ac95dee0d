"""The coefficients a scene's discretisation derives once (kernel, EOS, viscosities, no-slip tables), and
the named tuples the numba kernels take them in.

Everything here is fixed for a run, so it lives in one frozen object (:class:`Coefficients`) that the
terms of the step read; the per-step sphere state is packed by :meth:`SphereSet.table` into a
:data:`SphereTable` of the same style.
"""

from collections import namedtuple
from dataclasses import dataclass

import numpy as np

from .kernel import kernel_constants

DIM = 3.0  # D in the (D+2) factor of the Hu-Adams viscous term (Eq. 1)

#: Scalars of the summation density (Eq. 2): cut-off, 1/h, W normalisation.
KernelCoef = namedtuple("KernelCoef", "r_cut hinv w_norm")
#: Scalars of the pair forces (Eq. 1, 5): cut-off, 1/h, W' normalisation, (D+2) eta_s of the Hu-Adams term,
#: eta_s of Morris's form; and for the fluid-boundary pairs, whether they take Morris's form and whether
#: the velocity gradient takes the full v_A - v_B (fluid.boundary_viscous_form, fluid.boundary_gradient).
PairCoef = namedtuple("PairCoef", "r_cut hinv dw_norm visc eta_s boundary_morris grad_full")
#: The wall planes (rows: 2 k the low and 2 k + 1 the high wall of scene.walls[k]): a point of each plane,
#: the unit normal into the fluid, the wall velocity, and the no-slip cap and floor (length) of the
#: artificial velocity (physics.md 3.1).
WallTable = namedtuple("WallTable", "point normal vel cap floor")
#: The spheres (rows: sphere index): centre, radius, velocity, angular velocity, cap, floor (length),
#: surface-point form flag, torque-arm code (0 boundary particle, 1 fluid partner, 2 surface point;
#: `Sphere.torque_arm`), and the box length and periodic flags for minimum images (physics.md 3.2); under
#: Lees-Edwards shear the image offset along x and velocity jump of an image one box up z (else 0, 0).
SphereTable = namedtuple("SphereTable", "centre radius vel omega cap floor surface_point arm box_length "
                         "periodic offset jump")


def wall_table(scene):
    """The scene's :data:`WallTable`, or None without walls."""
    if not scene.walls:
        return None
    m = 2 * len(scene.walls)
    point, normal, vel = np.zeros((m, 3)), np.zeros((m, 3)), np.zeros((m, 3))
    cap, floor = np.zeros(m), np.zeros(m)
    for k, w in enumerate(scene.walls):
        ax = w.axis
        point[2 * k + 1, ax] = scene.domain.size[ax]
        normal[2 * k, ax] = 1.0
        normal[2 * k + 1, ax] = -1.0
        vel[2 * k], vel[2 * k + 1] = w.velocity_low, w.velocity_high
        cap[2 * k:2 * k + 2] = w.ratio_cap
        floor[2 * k:2 * k + 2] = w.d_floor * scene.domain.dx
    return WallTable(point, normal, vel, cap, floor)


def max_surface_speed(scene):
    """The fastest solid surface of the scene at the start (walls, prescribed or initial sphere motion, the
    Lees-Edwards images), for the sound-speed limit of dt."""
    speed = 0.0
    for w in scene.walls:
        speed = max(speed, float(np.abs(np.array([w.velocity_low, w.velocity_high])).max()))
    for sp in scene.spheres:
        speed = max(speed, float(np.linalg.norm(sp.velocity) + np.linalg.norm(sp.omega) * sp.radius))
    if scene.shear is not None:  # the sheared images move at +-rate L_z / 2 relative to the box centre
        speed = max(speed, abs(scene.shear.rate) * scene.domain.size[2] / 2)
    return speed


def solid_background(fluid, dx):
    """P0 / d_0^2: the background pressure P0 = c^2 (rho - rho0) over the rest number density d_0 = 1/dx^3
    squared, the pressure factor of the solid-solid pairs of fluid.boundary_pressure "balanced"
    (`boundary.solid_background_pairs`); 0 for "absolute"."""
    if fluid.boundary_pressure != "balanced":
        return 0.0
    return fluid.c_s**2 * (fluid.rho - fluid.rho0) * dx**6


@dataclass(frozen=True)
class Coefficients:
    """The constants of one run's discretisation, derived from its scene (see the module docstring)."""

    dx: float
    r_cut: float  # length units
    h: float
    mass: float  # particle mass rho dx^3
    c_s2: float
    rho0: float
    polymer: bool
    modulus: float  # eta_p / lambda (0 without a polymer)
    inv_lam: float  # 1 / lambda (0 without a polymer)
    body_force: np.ndarray
    fluid_morris: bool  # Morris's viscous form in the fluid-fluid pairs (fluid.viscous_form)
    kernel: KernelCoef
    pair: PairCoef
    walls: WallTable | None
    surface_speed: float
    solid_p0d2: float = 0.0  # P0/d_0^2 of the solid-solid background pairs (`solid_background`)

    @classmethod
    def from_scene(cls, scene):
        dom, fl = scene.domain, scene.fluid
        r_cut = dom.r_cut * dom.dx
        h, hinv, w_norm, dw_norm = kernel_constants(r_cut)
        pair = PairCoef(r_cut, hinv, dw_norm, (DIM + 2.0) * fl.eta_s, fl.eta_s,
                        fl.boundary_viscous_form == "morris", fl.boundary_gradient == "full")
        return cls(dx=dom.dx, r_cut=r_cut, h=h, mass=fl.rho * dom.dx**3, c_s2=fl.c_s**2, rho0=fl.rho0,
                   polymer=fl.polymer, modulus=fl.eta_p / fl.relaxation_time if fl.polymer else 0.0,
                   inv_lam=1.0 / fl.relaxation_time if fl.polymer else 0.0,
                   body_force=np.asarray(fl.body_force, dtype=np.float64),
                   fluid_morris=fl.viscous_form == "morris", kernel=KernelCoef(r_cut, hinv, w_norm),
                   pair=pair, walls=wall_table(scene), surface_speed=max_surface_speed(scene),
                   solid_p0d2=solid_background(fl, dom.dx))

    @property
    def hinv(self):
        return self.kernel.hinv

    @property
    def w_norm(self):
        return self.kernel.w_norm

    @property
    def dw_norm(self):
        return self.pair.dw_norm
