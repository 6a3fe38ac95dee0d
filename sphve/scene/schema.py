"""Frozen dataclasses describing one simulation scene, with the range checks that need no file context.

The loader (:mod:`sphve.scene.load`) checks keys and types; the checks here run on every construction, so a
scene built in code is held to the same rules as one read from TOML.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any

AXES = ("x", "y", "z")
LAYOUTS = ("auto", "slab", "box")
BALANCE_BY = ("count", "time")
SHEAR_STARTS = ("linear", "rest")
#: how `Suspension` draws its centres (scene/placement.py)
SUSPENSION_PLACEMENTS = ("sequential", "relaxed")
MOTIONS = ("free", "fixed", "prescribed")
NOSLIP_FORMS = ("rigid-frame", "surface-point")
#: Where the reaction of a fluid-sphere pair acts for the sphere's torque (`Sphere.torque_arm`).
TORQUE_ARMS = ("boundary", "fluid", "surface")
#: Viscous term of Eq. 1: the paper's Hu-Adams central form (default) or Morris et al. (1997)'s full-vector
#: form (an option: it conserves linear but not angular momentum; docs/validation.md compares them).
VISCOUS_FORMS = ("hu-adams", "morris")
#: Field metadata of the float keys where +inf is a value (no cap); the loader refuses inf everywhere else.
INF_ALLOWED = {"allow_inf": True}


def doc(meaning, default, also=()):
    """A scene key's row of the key table in docs/scenes.md, kept with its field (`sphve.scene.keytable`
    writes the table from these): its meaning, range and the source of its default; ``default`` the
    default column as written; ``also`` the sibling fields that share the row."""
    return {"doc": meaning, "default_doc": default, "also": tuple(also)}
#: Velocity difference of the conformation equation's gradient (Eq. 5) in fluid-sphere pairs: the full
#: v_A - v_B of the artificial velocity ("full", default: a rigidly co-rotating fluid then has the rigid
#: velocity gradient), or the pair velocity without the rigid rotation across the pair ("rotation-free").
BOUNDARY_GRADIENTS = ("full", "rotation-free")
#: How the background pressure P0 acts between solids (fluid.boundary_pressure): "absolute", the paper's:
#: only through the fluid, so once the fluid between two surfaces is squeezed out P0 pulls them together;
#: "balanced": the boundary particles of different solids within r_cut also push each other with P0 as if
#: the other were fluid at rest (`physics.boundary.solid_background_pairs`)
BOUNDARY_PRESSURES = ("absolute", "balanced")
#: "reflect": a fluid particle found inside a sphere or beyond a wall after the drift is put back outside by
#: its depth (`sphve.physics.exclusion`; sphve's, not the paper's); "none": nothing but the boundary pressure.
EXCLUSIONS = ("none", "reflect")
#: Placement of a sphere's boundary particles on each shell (`sphve.bodies.shells`): the authors' polar
#: rings, or turned, isotropised Fibonacci spirals (no preferred axis: docs/validation.md).
SHELL_PLACEMENTS = ("rings", "fibonacci")
#: Top-level ``model`` presets: the defaults they give the keys a scene leaves out (explicit keys win).
#: "sphve" (the default): the paper's central Hu-Adams term in fluid-fluid pairs (angular momentum), Morris
#: et al. (1997)'s full-vector form in fluid-boundary pairs, the artificial velocity uncapped with a floor
#: dx/2 on d_A: slip-free walls and spheres (docs/validation.md has the measurements behind it).
#: "paper": the paper exactly, Hu-Adams everywhere and Morris's cap 0.5 (beta_max = 1.5), no floor.
#: "morris": Morris's form everywhere, uncapped, floor dx/4: for solvent-only flows (its pair forces are
#: not central, so free spheres turn too fast). The sphve preset puts a sphere's boundary particles on
#: turned Fibonacci shells (no preferred axis, so no static anisotropic stress); "paper" and "morris" keep
#: the authors' polar rings (SHELL_PLACEMENTS). "sphve" balances the background pressure between solids
#: (BOUNDARY_PRESSURES), "paper" and "morris" keep the paper's "absolute" form. "sphve" lets the tangential
#: lubrication act on the surface velocities and as torques (``lubrication.torques``, issue 29), the others
#: on the translation only (the paper's, physics.md 4.5). Every preset leaves fluid that enters a solid to the
#: boundary pressure (``fluid.exclusion = "none"``): the lubrication tables were calibrated so (issue 29).
#: "sphve" scales Morris's limits of the automatic dt by DT_FACTORS (``time.*_factor``, issue 31: the
#: largest factors that keep every validation row within its tolerance, docs/accuracy.md "The time step");
#: "paper" and "morris" keep Morris's constants (factor 1).
DT_FACTOR_KEYS = ("sound_factor", "viscous_factor", "polymer_factor", "acceleration_factor")
#: the default model's factors: sound 2 (every sound-bound row passes at 3); viscous, polymer and acceleration
#: 1.25 (the stiff short-range cell goes unstable at 1.5 in its near-contact gap, walled cases at 2)
DT_FACTORS = {"sound_factor": 2.0, "viscous_factor": 1.25, "polymer_factor": 1.25,
              "acceleration_factor": 1.25}
MORRIS_DT = dict.fromkeys(DT_FACTOR_KEYS, 1.0)
MODELS = {"sphve": {"viscous_form": "hu-adams", "boundary_viscous_form": "morris", "ratio_cap": math.inf,
                    "d_floor": 0.5, "shells": "fibonacci", "boundary_pressure": "balanced",
                    "torque_arm": "fluid", "lubrication_form": "calibrated", "lubrication_torques": True,
                    "exclusion": "none", "dt_factors": DT_FACTORS},
          "paper": {"viscous_form": "hu-adams", "boundary_viscous_form": "hu-adams", "ratio_cap": 0.5,
                    "d_floor": 0.0, "shells": "rings", "boundary_pressure": "absolute",
                    "torque_arm": "boundary", "lubrication_form": "shifted", "lubrication_torques": False,
                    "exclusion": "none", "dt_factors": MORRIS_DT},
          "morris": {"viscous_form": "morris", "boundary_viscous_form": "morris", "ratio_cap": math.inf,
                     "d_floor": 0.25, "shells": "rings", "boundary_pressure": "absolute",
                     "torque_arm": "boundary", "lubrication_form": "shifted", "lubrication_torques": False,
                     "exclusion": "none", "dt_factors": MORRIS_DT}}
DEFAULT_MODEL = "sphve"
#: Particle elements an output writer can store (``output.fields``; `sphve.io.h5md.ELEMENTS` writes them).
OUTPUT_ELEMENTS = ("position", "velocity", "id", "species", "body", "density", "conformation",
                   "conformation_trace")
PRECISIONS = ("float64", "float32")
#: The checkpoint's file name in --out, and where a guard's stop leaves the state that broke (no
#: output.file may take them).
CHECKPOINT_FILE = "checkpoint.h5"
GUARD_CHECKPOINT = "checkpoint-guard.h5"
MULTIPLE_RTOL = 1e-9  # relative tolerance for "size is an integer multiple of dx"

# Vector aliases; the loader maps these annotation names to "list of 3 numbers/integers" in the file.
Vec3 = tuple[float, float, float]
IVec3 = tuple[int, int, int]
ZERO3: Vec3 = (0.0, 0.0, 0.0)


class SceneError(ValueError):
    """An invalid scene; ``str()`` is a single line naming the offending dotted key and its value.

    ``key`` holds that dotted key (None for errors about the whole file) so callers can point at it.
    """

    def __init__(self, message: str, key: str | None = None) -> None:
        super().__init__(" ".join(message.splitlines()))
        self.key = key


def format_value(value: Any, limit: int = 80) -> str:
    """Render a scene value roughly as TOML writes it (tuples as lists), truncated to ``limit`` characters."""
    if isinstance(value, (list, tuple)):
        text = "[" + ", ".join(format_value(v, limit) for v in value) + "]"
    else:
        text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def out_of_range(key: str, value: Any, rule: str) -> SceneError:
    """Build the standard one-line range error for ``key``."""
    return SceneError(f"{key} = {format_value(value)} is out of range: must be {rule}", key)


def auto_wall_layers(r_cut: float) -> int:
    """Boundary-particle layers used for ``walls.layers = 0``: ceil(1.05 r_cut), with r_cut in units of dx."""
    return math.ceil(1.05 * r_cut - 1e-9)


def _tuple3(obj: object, attr: str, key: str, kind: type = float) -> None:
    """Normalise a vector field to a tuple of three ``kind`` values so equality and hashing behave."""
    value = getattr(obj, attr)
    allowed = (int, float) if kind is float else (int,)
    if (
        not isinstance(value, (list, tuple))
        or len(value) != 3
        or not all(isinstance(v, allowed) and not isinstance(v, bool) for v in value)
    ):
        what = "numbers" if kind is float else "integers"
        raise SceneError(f"{key} = {format_value(value)} must be a list of 3 {what}", key)
    object.__setattr__(obj, attr, tuple(kind(v) for v in value))


@dataclass(frozen=True, kw_only=True)
class Domain:
    """Fluid region extent, lattice spacing and decomposition hints; walls (if any) sit outside ``size``."""

    size: Vec3 = field(metadata=doc(
        "fluid-region extent (Lx, Ly, Lz); each a whole multiple of `dx`",
        "required"))
    dx: float = field(metadata=doc(
        "lattice spacing, > 0",
        "required"))
    r_cut: float = field(default=4.0, metadata=doc(
        "cut-off in units of dx (>= 2); h = r_cut/3 (paper: 4 dx)",
        "4.0"))
    jitter: float = field(default=0.0, metadata=doc(
        "random lattice displacement in units of dx, [0, 0.5); a hash of the particle id, so independent "
        "of the rank count",
        "0.0"))
    seed: int = field(default=12345, metadata=doc(
        "seed of the jitter",
        "12345"))
    layout: str = field(default="auto", metadata=doc(
        "rank grid: \"auto\", \"slab\", \"box\"",
        "\"auto\""))
    dims: IVec3 | None = field(default=None, metadata=doc(
        "explicit rank grid (0 = let MPI choose)",
        "none"))

    def __post_init__(self) -> None:
        _tuple3(self, "size", "domain.size")
        if self.dims is not None:
            _tuple3(self, "dims", "domain.dims", int)
            if not all(d >= 0 for d in self.dims):
                raise out_of_range("domain.dims", self.dims, "3 integers >= 0 (0 = let MPI choose)")
        if not all(s > 0 for s in self.size):
            raise out_of_range("domain.size", self.size, "3 positive numbers")
        if not self.dx > 0:
            raise out_of_range("domain.dx", self.dx, "> 0")
        if not self.r_cut >= 2:
            raise out_of_range("domain.r_cut", self.r_cut, ">= 2 (in units of dx)")
        if not 0 <= self.jitter < 0.5:
            raise out_of_range("domain.jitter", self.jitter, "in [0, 0.5) (fraction of dx)")
        if not self.seed >= 0:
            raise out_of_range("domain.seed", self.seed, ">= 0")
        if self.layout not in LAYOUTS:
            raise out_of_range("domain.layout", self.layout, "one of " + ", ".join(map(repr, LAYOUTS)))
        for axis, length in zip(AXES, self.size, strict=True):
            n = round(length / self.dx)
            if n < 1 or abs(length - n * self.dx) > MULTIPLE_RTOL * length:
                raise SceneError(
                    f"domain.size = {format_value(self.size)} is not a multiple of domain.dx: "
                    f"{axis} extent {length!r} / dx {self.dx!r} = {length / self.dx:.6g} is not an integer",
                    "domain.size",
                )

    @property
    def cells(self) -> IVec3:
        """Number of lattice spacings along each axis (exact, since size is a multiple of dx)."""
        return tuple(round(s / self.dx) for s in self.size)  # type: ignore[return-value]

    @property
    def cutoff(self) -> float:
        """Cut-off radius in length units (``r_cut * dx``)."""
        return self.r_cut * self.dx


@dataclass(frozen=True, kw_only=True)
class Fluid:
    """Oldroyd-B matrix: total viscosity ``eta`` split by polymer fraction ``beta``, and a linear EOS."""

    rho: float = field(default=1.0, metadata=doc(
        "mass density; particle mass m = rho dx^3",
        "1.0"))
    eta: float = field(metadata=doc(
        "total viscosity eta_t = eta_s + eta_p",
        "required"))
    beta: float = field(default=0.0, metadata=doc(
        "eta_p / eta_t in [0, 1) (the paper's convention; 0 = Newtonian: no conformation arrays or work)",
        "0.0"))
    relaxation_time: float = field(default=0.0, metadata=doc(
        "lambda, > 0 when beta > 0",
        "0.0"))
    c_s: float = field(metadata=doc(
        "sound speed of the linear EOS P = c_s^2 (rho - rho0)",
        "required"))
    # the loader defaults it to 0.9 * rho (background pressure)
    rho0: float = field(metadata=doc(
        "reference density: background pressure 0.1 rho c_s^2, as in the authors' configurations (the "
        "paper does not state it; physics.md 1.1)",
        "0.9 rho"))
    body_force: Vec3 = field(default=ZERO3, metadata=doc(
        "acceleration on every fluid particle",
        "[0,0,0]"))
    # fluid-fluid pairs; the model preset sets it when the scene does not
    viscous_form: str = field(default="hu-adams", metadata=doc(
        "viscous term of Eq. 1 in fluid-fluid pairs: \"hu-adams\", the paper's (D+2) eta_s (1/d_i^2 + "
        "1/d_j^2) (e.v_ij)/r W' e (central forces: conserves angular momentum; 0.9717 of the continuum "
        "viscous force on a cubic lattice at r_cut = 4 dx), or \"morris\", eta_s (1/d_i^2 + 1/d_j^2) v_ij "
        "W'/r (Morris et al. 1997: 1.0004 on the lattice, not angular-momentum conserving)",
        "from `model` (\"hu-adams\")"))
    # fluid-boundary (wall, sphere) pairs; set by the model preset too
    boundary_viscous_form: str = field(default="morris", metadata=doc(
        "the same choice in fluid-boundary (wall and sphere) pairs, where the boundary particle takes the "
        "fluid partner's d; at a sphere Morris's form uses (1 + ratio)(v_A - u(r_A)), the pair velocity "
        "without the rigid rotation across the pair, so rigid co-rotation is force-free",
        "from `model` (\"morris\")"))
    # BOUNDARY_GRADIENTS
    boundary_gradient: str = field(default="full", metadata=doc(
        "the velocity difference of fluid-sphere pairs in the gradient of Eq. 5: \"full\" v_A - v_B (a "
        "rigidly co-rotating fluid then has the rigid velocity gradient next to the sphere: 0.058 Omega "
        "residual in dc/dt against 0.28 for \"rotation-free\", docs/validation.md) or \"rotation-free\"",
        "\"full\""))
    # BOUNDARY_PRESSURES; set by the model preset too
    boundary_pressure: str = field(default="balanced", metadata=doc(
        "how the background pressure P0 = c_s^2 (rho - rho0) acts between solids: \"absolute\", the paper's, "
        "only through the fluid, so once the fluid between two surfaces is squeezed out P0 presses on "
        "their wetted sides alone and pulls them together (-0.46 of the squeeze resistance at s = 0.01 a "
        "with c_s = 4); \"balanced\" (the default model's): the boundary particles of two solids within "
        "r_cut of each other (sphere-sphere, sphere-wall) also push each other with P0 as if the other "
        "were fluid at rest, -2 P0/d_0^2 W' e (Eq. 1's pressure term), equal and opposite, evaluated only "
        "for spheres within r_cut of another solid (a single sphere is unchanged bit for bit). "
        "docs/validation.md measures both",
        "from `model` (\"balanced\")"))
    # EXCLUSIONS: fluid found inside a solid after the drift
    exclusion: str = field(default="none", metadata=doc(
        "\"reflect\": a fluid particle found inside a sphere or beyond a wall plane after the drift is put "
        "back outside by its depth (its position reflected in the surface, velocity untouched: momentum "
        "kept); sphve's, not the paper's (`sphve.physics.exclusion`). settle-floor lets up to 8 particles "
        "graze into a settling sphere with \"none\" and none with \"reflect\" (gap and currents "
        "unchanged), but particles enter squeezed spheres too, and the calibrated squeeze-pair moves by "
        "-1.6 to -2.8 points with it (the tables were fitted with \"none\"): off by default until the "
        "tables are refitted with it (docs/validation.md)",
        "\"none\" (every `model`)"))

    def __post_init__(self) -> None:
        _tuple3(self, "body_force", "fluid.body_force")
        for key, allowed in (("viscous_form", VISCOUS_FORMS), ("boundary_viscous_form", VISCOUS_FORMS),
                             ("boundary_gradient", BOUNDARY_GRADIENTS),
                             ("boundary_pressure", BOUNDARY_PRESSURES), ("exclusion", EXCLUSIONS)):
            if getattr(self, key) not in allowed:
                rule = "one of " + ", ".join(map(repr, allowed))
                raise out_of_range(f"fluid.{key}", getattr(self, key), rule)
        if not self.rho > 0:
            raise out_of_range("fluid.rho", self.rho, "> 0")
        if not self.eta > 0:
            raise out_of_range("fluid.eta", self.eta, "> 0")
        if not 0 <= self.beta < 1:
            raise out_of_range("fluid.beta", self.beta, "in [0, 1)")
        if not self.relaxation_time >= 0:
            raise out_of_range("fluid.relaxation_time", self.relaxation_time, ">= 0")
        if self.beta > 0 and not self.relaxation_time > 0:
            raise out_of_range(
                "fluid.relaxation_time",
                self.relaxation_time,
                f"> 0 when fluid.beta > 0 (beta = {self.beta!r})",
            )
        if not self.c_s > 0:
            raise out_of_range("fluid.c_s", self.c_s, "> 0")
        if not 0 < self.rho0 <= self.rho:
            raise out_of_range("fluid.rho0", self.rho0, f"in (0, fluid.rho] = (0, {self.rho!r}]")

    @property
    def eta_s(self) -> float:
        """Solvent viscosity ``(1 - beta) eta``."""
        return (1.0 - self.beta) * self.eta

    @property
    def eta_p(self) -> float:
        """Polymer viscosity ``beta eta``."""
        return self.beta * self.eta

    @property
    def polymer(self) -> bool:
        """Whether the polymer stress is evolved at all (``beta > 0``)."""
        return self.beta > 0


@dataclass(frozen=True, kw_only=True)
class Walls:
    """Two planar walls at 0 and ``size[normal]`` along ``normal``, each moving tangentially.

    A scene has one such pair per wall axis (``[[walls]]`` entries; a single ``[walls]`` table is one
    entry). The checks that name the entry (``walls.normal`` or ``walls[i].normal``) run in :class:`Scene`.
    """

    normal: str = field(default="z", metadata=doc(
        "the walls are the planes 0 and size[normal]; axes without walls are periodic; one pair per axis",
        "\"z\""))
    velocity_low: Vec3 = field(default=ZERO3, metadata=doc(
        "tangential wall velocities",
        "[0,0,0]", also=('velocity_high',)))
    velocity_high: Vec3 = ZERO3
    # boundary-particle layers per wall; the loader resolves 0 to auto_wall_layers(r_cut)
    layers: int = field(metadata=doc(
        "boundary-particle layers per wall (5 at r_cut = 4; must be >= r_cut)",
        "ceil(1.05 r_cut)"))
    # cap on d_B/d_A in the artificial velocity; inf (the default model's) = none; 0.5 in Morris (1997) and
    # the authors' code (beta_max = 1.5, model = "paper"). The loader takes both from the model preset.
    ratio_cap: float = field(default=math.inf, metadata={**INF_ALLOWED, **doc(
        "cap on d_B/d_A in the Morris artificial velocity; inf = none (the default model); 0.5 (beta_max = "
        "1.5) in Morris 1997, the authors' code and `model = \"paper\"`, where "
        "it makes walls slip by ~0.2 dx",
        "from `model` (inf)")})
    # floor on d_A in units of dx (ratio d_B / max(d_A, d_floor dx)); 0 = none, as in Morris (1997)
    d_floor: float = field(default=0.5, metadata=doc(
        "floor on d_A in units of dx, [0, 1]: ratio d_B / max(d_A, d_floor dx); bounds the artificial "
        "velocity of a fluid particle very close to the wall; dx/2 is the only floor that meets every "
        "validation (docs/validation.md); 0 = none (Morris 1997, `model = \"paper\"`)",
        "from `model` (0.5)"))

    def __post_init__(self) -> None:
        _tuple3(self, "velocity_low", "walls.velocity_low")
        _tuple3(self, "velocity_high", "walls.velocity_high")

    def _check(self, key: str) -> None:
        """The checks that need only this wall pair; ``key`` is its place, ``walls`` or ``walls[i]``."""
        if not self.ratio_cap > 0:
            raise out_of_range(f"{key}.ratio_cap", self.ratio_cap, "> 0")
        if not 0 <= self.d_floor <= 1:
            raise out_of_range(f"{key}.d_floor", self.d_floor, "in [0, 1] (fraction of dx)")
        if self.normal not in AXES:
            raise out_of_range(f"{key}.normal", self.normal, "one of " + ", ".join(map(repr, AXES)))
        for name in ("velocity_low", "velocity_high"):
            velocity = getattr(self, name)
            if velocity[self.axis] != 0:
                raise SceneError(
                    f"{key}.{name} = {format_value(velocity)} has a component along the wall normal "
                    f"{self.normal!r}; walls may only move tangentially",
                    f"{key}.{name}",
                )
        if not self.layers >= 1:
            raise out_of_range(f"{key}.layers", self.layers, ">= 1")

    @property
    def axis(self) -> int:
        """Index (0, 1, 2) of the wall-normal direction."""
        return AXES.index(self.normal)


@dataclass(frozen=True, kw_only=True)
class Sphere:
    """A rigid sphere of boundary particles (paper Sec. II.B): free, fixed, or moved at prescribed V, Omega.

    Only the vectors are normalised here; the range checks name the sphere by its place in the scene
    (``spheres[i].radius``) and some need the domain, so :class:`Scene` runs them.
    """

    centre: Vec3 = field(metadata=doc(
        "initial centre; inside the fluid region (0 <= centre < size on every axis)",
        "required"))
    radius: float = field(metadata=doc(
        "radius a, >= 2 dx; diameter < size along every periodic axis; clear of the walls (centre -+ a "
        "strictly inside the channel) and of every other sphere (minimum-image distance along the periodic "
        "axes > a_i + a_j)",
        "required"))
    motion: str = field(default="free", metadata=doc(
        "\"free\" (moves under the SPH force and torque plus `force`), "
        "\"fixed\" (never moves), \"prescribed\" "
        "(moves with the given velocity and omega)",
        "\"free\""))
    # initial (free) or imposed (prescribed) translational velocity; zero when fixed
    velocity: Vec3 = field(default=ZERO3, metadata=doc(
        "translational velocity: initial for free, imposed for prescribed; must be zero for fixed",
        "[0,0,0]"))
    # initial (free) or imposed (prescribed) angular velocity; zero when fixed
    omega: Vec3 = field(default=ZERO3, metadata=doc(
        "angular velocity: initial for free, imposed for prescribed; must be zero for fixed",
        "[0,0,0]"))
    # the loader defaults it to fluid.rho (neutrally buoyant): mass rho_s 4/3 pi a^3
    density: float = field(metadata=doc(
        "sphere density rho_s, > 0 (default: neutrally buoyant); mass rho_s 4/3 pi a^3, moment of inertia "
        "2/5 M a^2. The SPH force enters the rigid body explicitly (velocity Verlet), so spheres much "
        "lighter than the fluid can meet the added-mass instability",
        "fluid.rho"))
    # constant external force on the sphere only, e.g. (rho_s - rho) V g
    force: Vec3 = field(default=ZERO3, metadata=doc(
        "constant net external force on the sphere only (not on the fluid), e.g. (rho_s - rho) V g for "
        "buoyancy-corrected gravity",
        "[0,0,0]"))
    # cap on d_B/d_A for this sphere's boundary particles (physics.md 3.2: 0.5); inf = no cap (default model)
    ratio_cap: float = field(default=math.inf, metadata={**INF_ALLOWED, **doc(
        "cap on d_B/d_A in the Morris artificial velocity for this sphere's boundary particles, > 0 "
        "(physics.md 3.2; as `walls.ratio_cap`)",
        "from `model` (inf)")})
    # floor on d_A in units of dx: ratio d_B / max(d_A, d_floor dx); 0 = none
    d_floor: float = field(default=0.5, metadata=doc(
        "floor on d_A in units of dx for this sphere, as `walls.d_floor`",
        "from `model` (0.5)"))
    # keep shells deeper than r_cut below the surface (no fluid pair reaches them)
    all_shells: bool = field(default=False, metadata=doc(
        "boundary-particle shells deeper than r_cut below the surface are left out, since no fluid "
        "particle ever interacts with them; true keeps them all",
        "false"))
    # Morris artificial velocity: mirror the velocity relative to the rigid-body field ("rigid-frame") or
    # relative to the surface point facing the fluid particle ("surface-point", physics.md 3.2); the latter
    # adds a spurious torque ~ r_cut/a on rotating spheres (docs/validation.md).
    noslip: str = field(default="rigid-frame", metadata=doc(
        "form of the Morris artificial velocity for a rotating sphere. \"rigid-frame\": the fluid velocity "
        "relative to the rigid-body field V + Omega x (r - R) is mirrored, v_B = u(r_B) - ratio (v_A - "
        "u(r_A)), so fluid co-rotating with the sphere feels no force. \"surface-point\" (physics.md 3.2, "
        "Bian et al. 2012, the authors' code): v_B = v_s - ratio (v_A - v_s) with v_s = V + Omega x (a n); "
        "it adds a spurious torque of relative size ~ r_cut/a (free rotation rate 13% high at a = 4 dx, "
        "docs/validation.md). Both are identical for a sphere that does not rotate. The default departs "
        "from physics.md; see docs/validation.md",
        "\"rigid-frame\""))
    # the lever arm of a fluid-sphere pair's reaction in the torque (Eq. 7): at the boundary particle
    # ("boundary", the paper's), at the fluid partner ("fluid": the pair conserves angular momentum) or
    # at the surface point facing the fluid partner ("surface"); the loader takes it from the model preset
    torque_arm: str = field(default="fluid", metadata=doc(
        "where the reaction of a fluid-sphere pair acts in the sphere's torque (Eq. 7). \"boundary\" (the "
        "paper's Eq. 7, \"paper\" and \"morris\"): at the boundary particle, a "
        "depth ~1 dx inside the surface; "
        "with Morris's non-central viscous force the prescribed-rotation torque then runs at a - 0.44 dx "
        "(0.70 of 8 pi eta a^3 Omega at a/dx = 4). \"fluid\": at the fluid partner, so every fluid-sphere "
        "pair conserves angular momentum exactly and the sphere's torque equals the torque the fluid "
        "carries (1.064, 1.034, 1.028 at a/dx = 4, 6, 8). \"surface\": at the surface point facing the fluid "
        "partner (0.896, 0.923). Forces, and so drag and settling, are the same for all three; "
        "docs/validation.md, \"The rotational coupling\"",
        "preset (\"fluid\" in \"sphve\")"))
    # boundary particles on each shell (SHELL_PLACEMENTS); the loader takes it from the model preset
    shells: str = field(default="fibonacci", metadata=doc(
        "placement of the boundary particles on each shell r_m = a - (m - 1/2) dx, the same count per "
        "shell either way. \"fibonacci\" (model \"sphve\"): a spherical "
        "Fibonacci spiral per shell, nudged to "
        "zero mean and an isotropic second moment, each shell turned by its own fixed seeded rotation, so "
        "the sphere has no preferred axis: a fluid at rest exerts an isotropic stress to 2.6e-4 p_0 phi. "
        "\"rings\" (models \"paper\" and \"morris\"; the authors' placement "
        "\"psfdrm\"): polar rings about the "
        "body z axis, which leave an anisotropic static stress of 1.7e-2 p_0 phi that turns with the "
        "sphere (`scripts/studies/sphere_static_stress.py`, docs/validation.md). Spheres placed by "
        "`[suspension]` take the model's placement",
        "from `model`"))

    def __post_init__(self) -> None:
        for name in ("centre", "velocity", "omega", "force"):
            _tuple3(self, name, f"spheres[].{name}")

    @property
    def volume(self) -> float:
        """Volume 4/3 pi a^3."""
        return 4.0 / 3.0 * math.pi * self.radius**3

    @property
    def mass(self) -> float:
        """Mass ``density * volume``."""
        return self.density * self.volume

    def _check(self, key: str) -> None:
        """The checks that need only the sphere itself; ``key`` is its place, e.g. ``spheres[0]``."""
        if not self.radius > 0:
            raise out_of_range(f"{key}.radius", self.radius, "> 0")
        if self.motion not in MOTIONS:
            raise out_of_range(f"{key}.motion", self.motion, "one of " + ", ".join(map(repr, MOTIONS)))
        if self.shells not in SHELL_PLACEMENTS:
            raise out_of_range(f"{key}.shells", self.shells,
                               "one of " + ", ".join(map(repr, SHELL_PLACEMENTS)))
        if not self.density > 0:
            raise out_of_range(f"{key}.density", self.density, "> 0")
        if not self.ratio_cap > 0:
            raise out_of_range(f"{key}.ratio_cap", self.ratio_cap, "> 0")
        if not 0 <= self.d_floor <= 1:
            raise out_of_range(f"{key}.d_floor", self.d_floor, "in [0, 1] (fraction of dx)")
        if self.noslip not in NOSLIP_FORMS:
            raise out_of_range(f"{key}.noslip", self.noslip, "one of " + ", ".join(map(repr, NOSLIP_FORMS)))
        if self.torque_arm not in TORQUE_ARMS:
            raise out_of_range(f"{key}.torque_arm", self.torque_arm,
                               "one of " + ", ".join(map(repr, TORQUE_ARMS)))
        if self.motion == "fixed":
            for name in ("velocity", "omega"):
                value = getattr(self, name)
                if any(v != 0 for v in value):
                    raise out_of_range(f"{key}.{name}", value, f"[0.0, 0.0, 0.0] when {key}.motion = 'fixed'")


LUBRICATION_VISCOSITIES = ("total", "solvent")
#: The normal lubrication law: shifted to zero at the cut-off (the paper's), or completing what SPH resolves
#: with the calibrated effective cut-off sigma(s/dx) (`sphve.bodies.calibration`).
LUBRICATION_FORMS = ("calibrated", "shifted")
CUTOFF_UNITS = ("dx", "radius")


@dataclass(frozen=True, kw_only=True)
class Lubrication:
    """Sphere-sphere (and optionally sphere-wall) lubrication of Eq. 8 (paper Sec. II.C, physics.md 4).

    Defaults as recommended in physics.md 4.2 (the authors' 2014 configurations): normal cut-off 2 dx (0.4 a
    at a/dx = 5), tangential cut-off a quarter of it, gap floor 1e-5 a, viscosity eta_t (the paper's
    "Oldroyd-B viscosity"; the authors' code reads the solvent's: "solvent"). Sphere-wall lubrication is
    off, as in the paper.
    """

    enabled: bool = field(default=True, metadata=doc(
        "sphere-sphere lubrication of Eq. 8 (physics.md 4): the normal 1/s and log terms and the "
        "tangential log term for general radii, each shifted to zero at its cut-off, integrated by the "
        "semi-implicit pairwise splitting (physics/shortrange.py). Nothing is compiled or run without two "
        "spheres",
        "true"))
    # normal cut-off s_c^n, in units of cutoff_unit
    cutoff: float = field(default=2.0, metadata=doc(
        "normal cut-off s_c^n of the \"shifted\" form in units of `cutoff_unit` (physics.md 4.2: 2 dx = 0.4 "
        "a at a/dx = 5); the tangential cut-off is `tangential_fraction` times it in both forms",
        "2.0"))
    # "dx" or "radius" (the mean sphere radius)
    cutoff_unit: str = field(default="dx", metadata=doc(
        "\"dx\" or \"radius\" (the mean sphere radius)",
        "\"dx\""))
    # s_c^t / s_c^n
    tangential_fraction: float = field(default=0.25, metadata=doc(
        "s_c^t / s_c^n (the authors' code)",
        "0.25"))
    # gap floor, in units of the pair's mean radius
    s_min: float = field(default=1e-5, metadata=doc(
        "gap floor in units of the pair's mean radius: s := max(s, s_min a)",
        "1e-5"))
    viscosity: str = field(default="total", metadata=doc(
        "\"total\" (eta_t, the paper's \"Oldroyd-B viscosity\") or \"solvent\" "
        "(eta_s, what the authors' code "
        "reads)",
        "\"total\""))
    # sphere-wall lubrication (Brenner's normal and the log tangential resistance)
    walls: bool = field(default=False, metadata=doc(
        "sphere-wall lubrication (Brenner's normal resistance a/s + 0.2 ln(a/s), the tangential (8/15) "
        "ln(a/s), shifted at the same cut-offs; the wall is an infinite-mass partner). Off, as in the paper",
        "false"))
    # the normal law (LUBRICATION_FORMS): "shifted" at ``cutoff`` (the paper's) or "calibrated" (the
    # table's sigma(s/dx); ``cutoff`` then sets only the tangential cut-off); the loader takes the preset's
    form: str = field(default="calibrated", metadata=doc(
        "the normal law. \"shifted\" (the paper's, \"paper\" and \"morris\"): "
        "the leading terms shifted to zero "
        "at `cutoff`. \"calibrated\": the correction F_exact - F_SPH, the same law shifted at an effective "
        "cut-off sigma(s/dx) that makes SPH plus the law exact, tabulated from prescribed squeezes "
        "(sphve/data/lubrication.json, written by `scripts/studies/lubrication_calibration.py`; pair and "
        "wall tables), a constant shift below the table, tapered to zero between 2 and 2.5 dx, never "
        "attractive; the tangential log law likewise at an effective cut-off sigma_t(s/dx) fitted on a "
        "sphere sliding along a wall without rotating (against Goldman, Cox & Brenner 1967; one table for "
        "pairs and walls), so `cutoff` and `tangential_fraction` are not used. The tables belong to "
        "calibrated conditions (Ma, P0 a/(eta U)); a scene far from them (a factor 2) is warned. "
        "docs/validation.md, \"Lubrication that subtracts what SPH resolves\"",
        "preset (\"calibrated\" in \"sphve\")"))
    # relative change of the sphere velocities between successive sweeps
    tolerance: float = field(default=1e-3, metadata=doc(
        "Gauss-Seidel sweeps of the backward-Euler lubrication step run until one changes the sphere "
        "velocities by less than this relative L2 difference (docs/validation.md: why not physics.md 4.6's "
        "sub-steps)",
        "1e-3"))
    max_sweeps: int = field(default=1024, metadata=doc(
        "cap on the sweeps (the authors' code's)",
        "1024"))
    # the tangential resistance on the surface velocities (rotation included) and as torques (issue 29,
    # `physics.spin_lubrication`); off: on the translation only, no torques (the paper's, physics.md 4.5);
    # the loader takes the preset's (MODELS: on for "sphve")
    torques: bool = field(default=False, metadata=doc(
        "the tangential resistance acts on the surface velocities (rotation included) and as torques, the "
        "Couette and pressure modes of the gap that reproduce the logarithmic terms of Jeffrey & Onishi "
        "(Y^A, Y^B, Y^C) and Goldman-Cox-Brenner (`sphve.physics.spin_lubrication`; issue 29); false: on "
        "the translation only, no torques (the paper's, physics.md 4.5)",
        "preset (true in \"sphve\"; \"paper\", \"morris\": false)"))

    def __post_init__(self) -> None:
        if not self.cutoff > 0:
            raise out_of_range("lubrication.cutoff", self.cutoff, "> 0")
        if self.cutoff_unit not in CUTOFF_UNITS:
            raise out_of_range("lubrication.cutoff_unit", self.cutoff_unit,
                               "one of " + ", ".join(map(repr, CUTOFF_UNITS)))
        if not 0 < self.tangential_fraction <= 1:
            raise out_of_range("lubrication.tangential_fraction", self.tangential_fraction, "in (0, 1]")
        if not 0 < self.s_min < 1:
            raise out_of_range("lubrication.s_min", self.s_min, "in (0, 1) (fraction of the radius)")
        if self.form not in LUBRICATION_FORMS:
            raise out_of_range("lubrication.form", self.form,
                               "one of " + ", ".join(map(repr, LUBRICATION_FORMS)))
        if self.viscosity not in LUBRICATION_VISCOSITIES:
            raise out_of_range("lubrication.viscosity", self.viscosity,
                               "one of " + ", ".join(map(repr, LUBRICATION_VISCOSITIES)))
        if not 0 < self.tolerance < 1:
            raise out_of_range("lubrication.tolerance", self.tolerance, "in (0, 1)")
        if not self.max_sweeps >= 2:
            raise out_of_range("lubrication.max_sweeps", self.max_sweeps, ">= 2")


@dataclass(frozen=True, kw_only=True)
class Repulsion:
    """The exponential repulsion of Eq. 9, F = force tau e^{-tau s}/(1 - e^{-tau s}), shifted to zero and cut
    at s = cut/tau (the authors' code), s clipped at s_min a; between spheres and, with ``walls``, between a
    sphere and a wall. force = 0 turns it off (the default)."""

    # F_rep
    force: float = field(default=0.0, metadata=doc(
        "F_rep of Eq. 9, F = F_rep tau e^{-tau s}/(1 - e^{-tau s}); 0 = no repulsion. The paper: 2.115, "
        "21.15 (two spheres), 100 (sedimentation)",
        "0.0"))
    # 1/length
    tau: float = field(default=1000.0, metadata=doc(
        "tau in 1/length (the paper: 1/tau = 0.001 a to 0.05 a; 20 and 1 in the sedimentation runs)",
        "1000.0"))
    # cut-off in units of 1/tau
    cut: float = field(default=5.0, metadata=doc(
        "the repulsion is shifted to zero and cut at s = cut/tau (the authors' code)",
        "5.0"))
    # gap floor, in units of the radius
    s_min: float = field(default=1e-6, metadata=doc(
        "gap floor in units of the radius",
        "1e-6"))
    walls: bool = field(default=True, metadata=doc(
        "sphere-wall repulsion (the wall as partner, along its normal), so a settling sphere stops at the "
        "floor",
        "true"))

    def __post_init__(self) -> None:
        if not self.force >= 0:
            raise out_of_range("repulsion.force", self.force, ">= 0 (0 = no repulsion)")
        if not self.tau > 0:
            raise out_of_range("repulsion.tau", self.tau, "> 0 (1/length)")
        if not self.cut > 0:
            raise out_of_range("repulsion.cut", self.cut, "> 0 (in units of 1/tau)")
        if not 0 < self.s_min < 1:
            raise out_of_range("repulsion.s_min", self.s_min, "in (0, 1) (fraction of the radius)")


@dataclass(frozen=True, kw_only=True)
class Balance:
    """Dynamic load balance: every ``every`` steps (0 = off, the default), if the busiest rank carries more
    than ``threshold`` times the mean load, move the subdomain edges ``relax`` of the way to equal loads
    (`decomposition.balance`). ``by = "count"`` weighs every particle alike; ``"time"`` shares each rank's
    measured step time since the last balance over its particles (sphere and wall particles cost more)."""

    every: int = field(default=0, metadata=doc(
        "steps between load-balance checks on more than one rank: the subdomain edges of each split "
        "direction move towards equal rank loads (`decomposition.balance`, the rows migrate with their "
        "rates; a checkpoint keeps the moved edges)",
        "0 (off)"))
    by: str = field(default="count", metadata=doc(
        "the load: \"count\" (every particle alike) or \"time\" (each rank's busy seconds since the last "
        "check, without its ghost exchange, migration and reductions, shared over its particles)",
        "\"count\""))
    relax: float = field(default=0.5, metadata=doc(
        "fraction of the way to the equal-load edges taken at each move (1 = all the way; smaller smooths "
        "a noisy \"time\" load)",
        "0.5"))
    threshold: float = field(default=1.05, metadata=doc(
        "move only when the busiest rank's load exceeds this times the mean",
        "1.05"))

    def __post_init__(self) -> None:
        if not self.every >= 0:
            raise out_of_range("balance.every", self.every, ">= 0 steps (0 = off)")
        if self.by not in BALANCE_BY:
            raise out_of_range("balance.by", self.by, " or ".join(map(repr, BALANCE_BY)))
        if not 0 < self.relax <= 1:
            raise out_of_range("balance.relax", self.relax, "in (0, 1] (1 = straight to equal loads)")
        if not self.threshold >= 1:
            raise out_of_range("balance.threshold", self.threshold, ">= 1 (max/mean rank load)")


@dataclass(frozen=True, kw_only=True)
class Shear:
    """Lees-Edwards shear of the periodic box (instead of walls): flow along x, gradient along z, vorticity
    along y; the images across the z boundary slide along x at ``rate`` L_z (`decomposition.LeesEdwards`).
    ``start = "linear"`` starts the fluid on the steady profile v_x = rate (z - L_z/2), ``"rest"`` at rest
    (a start-up from the sliding images)."""

    rate: float = field(metadata=doc(
        "Lees-Edwards shear rate of a box without walls: flow along x, gradient along z, vorticity along "
        "y; the images across the z boundary slide by rate L_z t along x with the velocity jump rate L_z "
        "(`decomposition.LeesEdwards`); the run writes `stress/*` rows (the stress tensor by parts: "
        "kinetic, pressure, viscous, polymer, lubrication, repulsion, total; and split another way, the "
        "fluid-sphere pairs' stresslet and the particle phase's stress); spheres cross the shear "
        "boundary; not with walls or `domain.dims` that split x. With spheres keep the default Hu-Adams "
        "fluid-fluid term: Morris's form is not central, so it carries an antisymmetric stress that spins "
        "a free sphere too fast (0.64 instead of rate/2, measured)",
        "(no [shear] table: no shear)"))
    start: str = field(default="linear", metadata=doc(
        "initial velocity: \"linear\" (the steady profile v_x = rate (z - L_z/2); free spheres add the "
        "affine motion V = u(R), Omega = rate/2 e_y to their given velocity and omega) or \"rest\" (a "
        "start-up from the sliding images)",
        "\"linear\""))

    def __post_init__(self) -> None:
        if not math.isfinite(self.rate) or self.rate == 0:
            raise out_of_range("shear.rate", self.rate, "a finite, non-zero shear rate")
        if self.start not in SHEAR_STARTS:
            raise out_of_range("shear.start", self.start, " or ".join(map(repr, SHEAR_STARTS)))


@dataclass(frozen=True, kw_only=True)
class Suspension:
    """Spheres placed at random without overlap (``placement``, `scene.placement`): as many
    equal spheres of ``radius`` as make the volume fraction nearest ``phi``, from the generator seeded with
    ``seed`` (the same centres on every rank and machine), each surface gap at least ``min_gap`` radii,
    also to the periodic images. They are added after the scene's own [[spheres]], free, of ``density``
    (default fluid.rho: neutrally buoyant)."""

    phi: float = field(metadata=doc(
        "volume fraction of the random spheres, in (0, 0.5): as many spheres as make it nearest phi, added "
        "after the `[[spheres]]` entries; random sequential addition jams near 0.38, use placement = "
        "\"relaxed\" above (a scene it cannot place is refused naming suspension.phi)",
        "(no [suspension] table: none)"))
    radius: float = field(metadata=doc(
        "their radius",
        "required"))
    seed: int = field(default=0, metadata=doc(
        "seed of the placement (numpy's default_rng): the same centres on every rank and machine",
        "0"))
    min_gap: float = field(default=0.05, metadata=doc(
        "smallest surface gap at placement, in radii, also to the periodic images and the `[[spheres]]`",
        "0.05"))
    placement: str = field(default="sequential", metadata=doc(
        "how the centres are drawn: \"sequential\" (random sequential addition, jams near phi 0.38) or "
        "\"relaxed\" (all drawn at once, then overlaps pushed apart: reaches phi 0.4-0.5)",
        "\"sequential\""))
    # the loader defaults it to fluid.rho
    density: float = field(metadata=doc(
        "their density (neutrally buoyant by default); they are free, with the model's no-slip keys",
        "fluid.rho"))

    def __post_init__(self) -> None:
        if not 0 < self.phi < 0.5:
            raise out_of_range("suspension.phi", self.phi, "in (0, 0.5)")
        if not self.radius > 0:
            raise out_of_range("suspension.radius", self.radius, "> 0")
        if not self.min_gap >= 0:
            raise out_of_range("suspension.min_gap", self.min_gap, ">= 0 (in radii)")
        if self.placement not in SUSPENSION_PLACEMENTS:
            raise out_of_range("suspension.placement", self.placement,
                               " or ".join(map(repr, SUSPENSION_PLACEMENTS)))
        if not self.density > 0:
            raise out_of_range("suspension.density", self.density, "> 0")
        if self.seed < 0:
            raise out_of_range("suspension.seed", self.seed, ">= 0")


@dataclass(frozen=True, kw_only=True)
class Time:
    """Run length and step control; ``dt = 0`` means choose it from the stability limits."""

    t_end: float = field(metadata=doc(
        "end time",
        "required"))
    dt: float = field(default=0.0, metadata=doc(
        "fixed time step; refused above the stability limits unless `time.force_dt`",
        "0 (automatic)"))
    force_dt: bool = field(default=False, metadata=doc(
        "run a fixed dt above the limits anyway",
        "false"))
    max_steps: int = field(default=0, metadata=doc(
        "stop at this step of the whole simulation (a restart continues to it)",
        "0 (none)"))
    # the automatic dt's limits (physics.md 7.2), each scaled by its factor; `sphve plan` states the result
    sound_factor: float = field(default=1.0, metadata=doc(
        "factor on the sound (CFL) limit 0.25 h/(c_s + fastest surface) of the automatic dt",
        "from `model` (2; 1 in \"paper\" and \"morris\", Morris et al. 1997)"))
    viscous_factor: float = field(default=1.0, metadata=doc(
        "factor on the viscous limit 0.125 h^2 rho/eta_s of the automatic dt",
        "from `model` (1.25; 1 in \"paper\" and \"morris\", Morris et al. 1997)"))
    polymer_factor: float = field(default=1.0, metadata=doc(
        "factor on the polymer limit, the looser of 0.125 h^2 rho/eta_p and 0.25 h/c_e (c_e the elastic "
        "shear-wave speed)",
        "from `model` (1.25; 1 in \"paper\" and \"morris\")"))
    acceleration_factor: float = field(default=1.0, metadata=doc(
        "factor on the acceleration limit 0.25 sqrt(h/max|a|), for the automatic dt and for the guard on a "
        "fixed one",
        "from `model` (1.25; 1 in \"paper\" and \"morris\", Morris et al. 1997)"))

    def __post_init__(self) -> None:
        if not self.t_end > 0:
            raise out_of_range("time.t_end", self.t_end, "> 0")
        for key in DT_FACTOR_KEYS:
            value = getattr(self, key)
            if not (math.isfinite(value) and value > 0):
                raise out_of_range(f"time.{key}", value, "finite and > 0 (1: the limit as published)")
        if not self.dt >= 0:
            raise out_of_range("time.dt", self.dt, ">= 0 (0 = automatic)")
        if not self.max_steps >= 0:
            raise out_of_range("time.max_steps", self.max_steps, ">= 0 (0 = unlimited)")


@dataclass(frozen=True, kw_only=True)
class Guards:
    """Checks after every step that stop a run going wrong (exit status 3, a last frame and
    ``checkpoint-guard.h5``): non-finite values, a conformation tensor that is not positive definite, a
    density error above ``density_error``, a Mach number max|v|/c_s above ``mach``, a fluid particle more
    than ``wall_margin`` dx beyond a wall plane, overlapping spheres, and a fixed dt above the acceleration
    limit (an automatic dt adapts instead)."""

    enabled: bool = field(default=True, metadata=doc(
        "the step guards (non-finite, conformation SPD, density, Mach, wall, overlap); a violation stops "
        "the run with exit 3",
        "true"))
    # max |m d - rho| / rho over the fluid
    density_error: float = field(default=0.3, metadata=doc(
        "bound on max abs(m d - rho)/rho over the fluid",
        "0.3"))
    # max |v| / c_s over the fluid (weakly compressible SPH wants <= 0.1)
    mach: float = field(default=0.5, metadata=doc(
        "bound on max abs(v)/c_s over the fluid (weakly compressible SPH wants about 0.1)",
        "0.5"))
    # in dx, beyond a wall plane
    wall_margin: float = field(default=0.5, metadata=doc(
        "depth (in dx) beyond a wall plane at which a fluid particle counts as through the wall",
        "0.5"))

    def __post_init__(self) -> None:
        for name in ("density_error", "mach", "wall_margin"):
            if not getattr(self, name) > 0:
                raise out_of_range(f"guards.{name}", getattr(self, name), "> 0")


def _check_output_file(key: str, name: str) -> None:
    """An output file name: relative, inside --out (no '..' part), not empty, not a folder."""
    parts = name.replace("\\", "/").split("/")
    if not name or name.endswith("/"):
        raise out_of_range(key, name, "a file name (relative to --out)")
    if name.startswith("/") or os.path.isabs(name):
        raise out_of_range(key, name, "a file name relative to --out, not an absolute path")
    if ".." in parts:
        raise out_of_range(key, name, "inside --out (no '..' component)")
    if name.lower().endswith((".frames", ".tmp", ".xmf")) or parts[-1] in (CHECKPOINT_FILE, GUARD_CHECKPOINT):
        raise out_of_range(key, name, f"not a name sphve keeps for itself (*.frames, *.tmp, *.xmf, "
                           f"{CHECKPOINT_FILE}, {GUARD_CHECKPOINT})")


def _check_cadence(key: str, obj: Any) -> None:
    """The particle-frame cadences of a writer: each >= 0, at least one > 0."""
    for name in ("every", "every_steps", "every_wall"):
        value = getattr(obj, name)
        if not value >= 0:
            raise out_of_range(f"{key}.{name}", value, ">= 0 (0 = off)")
    if not (obj.every > 0 or obj.every_steps > 0 or obj.every_wall > 0):
        raise SceneError(f"{key}: every = {obj.every!r}, every_steps = {obj.every_steps!r} and "
                         f"every_wall = {obj.every_wall!r} are all off: give at least one > 0",
                         f"{key}.every")


def _check_fields(key: str, fields: tuple[str, ...], precision: str) -> None:
    for name in fields:
        if name not in OUTPUT_ELEMENTS:
            raise out_of_range(f"{key}.fields", list(fields), "a list of " + ", ".join(OUTPUT_ELEMENTS))
    if len(set(fields)) != len(fields):
        raise out_of_range(f"{key}.fields", list(fields), "a list without repeats")
    if precision not in PRECISIONS:
        raise out_of_range(f"{key}.precision", precision, " or ".join(map(repr, PRECISIONS)))


@dataclass(frozen=True, kw_only=True)
class Output:
    """The main particle writer (file, cadences, fields, precision), the light per-body writer, the
    checkpoints and the progress line.

    Particle frames: every ``every`` of simulated time, every ``every_steps`` steps and every ``every_wall``
    wall seconds (0 = off; any that is due writes a frame), at the start and at the end. ``fields`` selects
    elements (empty: all), ``precision`` stores float elements as float64 or float32. The per-body writer
    (sphere state, wall forces, global diagnostics) writes a row every ``bodies_every`` steps (0 = off) into
    ``bodies_file``.
    Checkpoints (``checkpoint.h5`` in --out): every ``checkpoint_every`` of simulated time and every
    ``checkpoint_wall`` wall seconds (0 = off), and always at the end and on SIGTERM or SIGUSR1.
    """

    # the loader defaults it to time.t_end / 10
    every: float = field(metadata=doc(
        "simulated time between particle frames (0 = off if another cadence is on)",
        "t_end/10"))
    every_steps: int = field(default=0, metadata=doc(
        "steps between particle frames",
        "0 (off)"))
    every_wall: float = field(default=0.0, metadata=doc(
        "wall seconds between particle frames",
        "0 (off)"))
    log_every: int = field(default=100, metadata=doc(
        "steps between progress lines",
        "100"))
    file: str = field(default="sphve.h5", metadata=doc(
        "particle file name inside `--out` (relative, no `..`; its frames go to `<stem>.frames/`, its XDMF "
        "sidecar to `<stem>.xmf`)",
        "\"sphve.h5\""))
    fields: tuple[str, ...] = field(default=(), metadata=doc(
        "elements of the particle frames: position, velocity, id (always), species, body, density, "
        "conformation, conformation_trace",
        "[] (all)"))
    precision: str = field(default="float64", metadata=doc(
        "\"float32\" stores the float elements in single precision",
        "\"float64\""))
    bodies_every: int = field(default=10, metadata=doc(
        "steps between per-body rows (sphere state, wall forces, diagnostics); 0 = off",
        "10"))
    bodies_file: str = field(default="bodies.h5", metadata=doc(
        "the per-body file inside `--out`",
        "\"bodies.h5\""))
    checkpoint_every: float = field(default=0.0, metadata=doc(
        "simulated time between checkpoints (`checkpoint.h5`; always at the end and on SIGTERM/SIGUSR1)",
        "0 (off)"))
    checkpoint_wall: float = field(default=0.0, metadata=doc(
        "wall seconds between checkpoints (`--checkpoint-wall` overrides)",
        "0 (off)"))

    def __post_init__(self) -> None:
        object.__setattr__(self, "fields", tuple(self.fields))
        _check_cadence("output", self)
        if not self.log_every > 0:
            raise out_of_range("output.log_every", self.log_every, "> 0")
        _check_output_file("output.file", self.file)
        _check_fields("output", self.fields, self.precision)
        _check_output_file("output.bodies_file", self.bodies_file)
        if os.path.splitext(self.bodies_file)[0] == os.path.splitext(self.file)[0]:
            raise SceneError(f"output.bodies_file = {self.bodies_file!r} shares its name (without extension) "
                             f"with output.file = {self.file!r}", "output.bodies_file")
        if not self.bodies_every >= 0:
            raise out_of_range("output.bodies_every", self.bodies_every, ">= 0 (0 = off)")
        for name in ("checkpoint_every", "checkpoint_wall"):
            if not getattr(self, name) >= 0:
                raise out_of_range(f"output.{name}", getattr(self, name), ">= 0 (0 = off)")


@dataclass(frozen=True, kw_only=True)
class Writer:
    """An extra particle writer (``[[writers]]``): its own file, cadences, fields and precision, e.g. a
    float32 file of positions every 10 steps beside the main one."""

    file: str = field(metadata=doc(
        "an extra particle writer (`[[writers]]`): its file inside `--out`",
        "required"))
    every: float = field(default=0.0, metadata=doc(
        "its cadences (at least one > 0)",
        "0 (off)", also=('every_steps', 'every_wall')))
    every_steps: int = 0
    every_wall: float = 0.0
    fields: tuple[str, ...] = field(default=(), metadata=doc(
        "its elements and precision, as in `output`",
        "[], \"float64\"", also=('precision',)))
    precision: str = "float64"

    def _check(self, key: str) -> None:
        object.__setattr__(self, "fields", tuple(self.fields))
        _check_cadence(key, self)
        _check_output_file(f"{key}.file", self.file)
        _check_fields(key, self.fields, self.precision)


@dataclass(frozen=True, kw_only=True)
class Scene:
    """A complete, validated scene; ``walls`` holds one wall pair per wall axis (none: a periodic box)."""

    name: str = field(metadata=doc(
        "",
        "file stem, \"\"", also=('description',)))
    description: str = ""
    # the preset that supplied the viscous forms and no-slip keys not set (MODELS)
    model: str = field(default=DEFAULT_MODEL, metadata=doc(
        "preset for the model keys a scene leaves out (explicit keys win). \"sphve\" (the default): the "
        "paper's Hu-Adams term in fluid-fluid pairs, Morris's full-vector form in fluid-boundary pairs, "
        "artificial velocity uncapped (`ratio_cap = inf`) with a floor dx/2 on d_A (`d_floor = 0.5`); "
        "every validation passes with it. \"paper\": the paper exactly, Hu-Adams everywhere, cap 0.5 "
        "(beta_max = 1.5), no floor; walls and spheres slip by ~0.2 dx. \"morris\": Morris's form "
        "everywhere, uncapped, floor dx/4; for solvent-only flows (free spheres turn 35% too fast; `sphve "
        "run` warns). docs/validation.md measures all three. No-slip form per preset: every preset uses "
        "the rigid-frame artificial velocity at spheres (`spheres[i].noslip`) and the planar mirror at "
        "walls; \"sphve\" and \"morris\" remove the rigid rotation across the "
        "pair from Morris's viscous force "
        "at a sphere; shell placement per preset (`spheres[i].shells`): \"fibonacci\" in \"sphve\", the "
        "authors' \"rings\" in \"paper\" and \"morris\"; the background pressure between solids "
        "(`fluid.boundary_pressure`): \"balanced\" in \"sphve\", the paper's \"absolute\" in \"paper\" and "
        "\"morris\"; the lever arm of the fluid-sphere reactions in the torque (`spheres[i].torque_arm`): "
        "\"fluid\" in \"sphve\", the paper's \"boundary\" in \"paper\" and "
        "\"morris\"; the normal lubrication law "
        "(`lubrication.form`): \"calibrated\" in \"sphve\", the paper's "
        "\"shifted\" in \"paper\" and \"morris\"; "
        "lubrication torques (`lubrication.torques`): on in \"sphve\", off (the paper's) in \"paper\" and "
        "\"morris\"",
        "\"sphve\""))
    domain: Domain
    fluid: Fluid
    walls: tuple[Walls, ...] = field(default=(), metadata=doc(
        "one `[walls]` table (a wall pair) or a `[[walls]]` array of tables, one entry per wall axis (up "
        "to three: a closed box). Errors name a single table's keys `walls.key` and array entries "
        "`walls[i].key`; `--set walls.0.key=...` indexes an array. Boundary particles fill the layers "
        "beyond each plane; where slabs meet (edges, corners) a particle belongs to the plane it is least "
        "deep behind (its distance and normal in the no-slip rule are that plane's, and it moves with that "
        "wall)",
        "none"))
    spheres: tuple[Sphere, ...] = ()
    lubrication: Lubrication = field(default_factory=Lubrication)
    repulsion: Repulsion = field(default_factory=Repulsion)
    time: Time
    output: Output
    guards: Guards = field(default_factory=Guards)
    balance: Balance = field(default_factory=Balance)
    shear: Shear | None = None
    suspension: Suspension | None = None  # already expanded into spheres (the last ones) by the loader
    writers: tuple[Writer, ...] = ()

    def __post_init__(self) -> None:
        walls = () if self.walls is None else (self.walls,) if isinstance(self.walls, Walls) else self.walls
        object.__setattr__(self, "walls", tuple(walls))
        object.__setattr__(self, "spheres", tuple(self.spheres))
        for name, cls in (("walls", Walls), ("spheres", Sphere)):
            for entry in getattr(self, name):
                if not isinstance(entry, cls):
                    raise TypeError(f"Scene.{name} holds a {type(entry).__name__}, not a {cls.__name__}")
        seen: dict[str, str] = {}
        for index, walls in enumerate(self.walls):
            key = self.wall_key(index)
            walls._check(key)
            self._check_walls(key, walls)
            if walls.normal in seen:
                raise SceneError(f"{key}.normal = {walls.normal!r} repeats {seen[walls.normal]}.normal: "
                                 "one wall pair per axis", f"{key}.normal")
            seen[walls.normal] = key
        for index, sphere in enumerate(self.spheres):
            self._check_sphere(f"spheres[{index}]", sphere)
        self._check_sphere_overlaps()
        self._check_shear()
        object.__setattr__(self, "writers", tuple(self.writers))
        stems = {os.path.splitext(self.output.file)[0]: "output.file",
                 os.path.splitext(self.output.bodies_file)[0]: "output.bodies_file"}
        for index, writer in enumerate(self.writers):
            key = f"writers[{index}]"
            writer._check(key)
            stem = os.path.splitext(writer.file)[0]  # the name of its segment folder and sidecar
            if stem in stems:
                raise SceneError(f"{key}.file = {writer.file!r} shares its name (without extension) with "
                                 f"{stems[stem]}: its segments and sidecar would be the same files",
                                 f"{key}.file")
            stems[stem] = f"{key}.file"

    def _check_shear(self) -> None:
        """Lees-Edwards shear replaces walls and keeps the flow direction x whole."""
        if self.shear is None:
            return
        if self.walls:
            raise SceneError(f"shear.rate = {self.shear.rate!r} with [walls]: Lees-Edwards shear replaces "
                             "the walls (the box is periodic in every direction): remove one", "shear")
        dims = self.domain.dims
        if dims is not None and dims[0] > 1:
            raise SceneError(f"domain.dims = {format_value(dims)} splits x, the flow direction of the "
                             "Lees-Edwards shear, which must stay whole (dims[0] = 1 or 0)", "domain.dims")

    def wall_key(self, index: int) -> str:
        """How errors name wall pair ``index``: ``walls`` when there is one, else ``walls[index]``."""
        return "walls" if len(self.walls) == 1 else f"walls[{index}]"

    def _check_walls(self, key: str, walls: Walls) -> None:
        """Wall checks that need the domain: thick enough for the cut-off, channel at least two cut-offs."""
        domain = self.domain
        if walls.layers < domain.r_cut:
            raise out_of_range(
                f"{key}.layers",
                walls.layers,
                f">= domain.r_cut = {domain.r_cut!r} (wall thinner than the cut-off)",
            )
        width = domain.size[walls.axis]
        if domain.cells[walls.axis] < 2 * domain.r_cut * (1 - MULTIPLE_RTOL):
            raise SceneError(
                f"domain.size = {format_value(domain.size)} is too small along the wall normal "
                f"{walls.normal!r}: channel width {width!r} is narrower than two cut-offs "
                f"(2 * r_cut * dx = {2 * domain.cutoff:.6g})",
                "domain.size",
            )

    def _check_sphere(self, key: str, sphere: Sphere) -> None:
        """One sphere against the domain: resolved, centred in the fluid region, clear of walls and images."""
        sphere._check(key)
        domain, radius = self.domain, sphere.radius
        if not radius >= 2 * domain.dx:
            raise out_of_range(f"{key}.radius", radius, f">= 2 domain.dx = {2 * domain.dx!r}")
        for axis, (centre, length) in enumerate(zip(sphere.centre, domain.size, strict=True)):
            if not 0 <= centre < length:
                raise SceneError(
                    f"{key}.centre = {format_value(sphere.centre)} is outside the fluid region: "
                    f"{AXES[axis]} = {centre!r} is not in [0, {length!r})",
                    f"{key}.centre",
                )
        for axis, periodic in enumerate(self.periodic):
            length = domain.size[axis]
            if periodic and not 2 * radius < length:
                raise SceneError(
                    f"{key}.radius = {radius!r} makes the sphere larger than the box: diameter "
                    f"{2 * radius!r} >= periodic {AXES[axis]} extent {length!r}",
                    f"{key}.radius",
                )
        for index, walls in enumerate(self.walls):
            axis = walls.axis
            centre, length = sphere.centre[axis], domain.size[axis]
            for wall, gap in ((0.0, centre - radius), (length, length - centre - radius)):
                if not gap > 0:
                    raise SceneError(
                        f"{key}.centre = {format_value(sphere.centre)} with {key}.radius = {radius!r} "
                        f"overlaps the wall at {AXES[axis]} = {wall!r} "
                        f"({self.wall_key(index)}.normal = {AXES[axis]!r})",
                        f"{key}.centre",
                    )

    def _check_sphere_overlaps(self) -> None:
        """No two spheres may overlap; distances are minimum-image along the periodic axes."""
        size, periodic = self.domain.size, self.periodic
        for j, b in enumerate(self.spheres):
            for i, a in enumerate(self.spheres[:j]):
                squared = 0.0
                for axis in range(3):
                    d = a.centre[axis] - b.centre[axis]
                    if periodic[axis]:
                        d -= size[axis] * round(d / size[axis])
                    squared += d * d
                distance, reach = math.sqrt(squared), a.radius + b.radius
                if not distance > reach:
                    raise SceneError(
                        f"spheres[{i}] and spheres[{j}] overlap: centre distance {distance:.6g} "
                        f"(minimum image) <= radii sum {reach:.6g} "
                        f"(spheres[{i}].centre = {format_value(a.centre)}, "
                        f"spheres[{j}].centre = {format_value(b.centre)})",
                        f"spheres[{j}].centre",
                    )

    @property
    def periodic(self) -> tuple[bool, bool, bool]:
        """Periodicity per axis: every axis without a wall pair is periodic."""
        wall_axes = {w.axis for w in self.walls}
        return tuple(axis not in wall_axes for axis in range(3))  # type: ignore[return-value]
