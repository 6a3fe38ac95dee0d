"""Sphere set-up, rigid-body stepping and the sphere no-slip velocity (issue: spheres)."""

import numpy as np
import pytest
from mpi4py import MPI

from sphve.bodies.spheres import SphereSet
from sphve.core import lattice
from sphve.core.model import SphereTable
from sphve.core.simulation import Simulation
from sphve.core.state import FLUID, SPHERE
from sphve.physics.noslip import sphere_relative_velocity
from sphve.scene import load_scene

BOX = {"domain": {"size": [4.0, 4.0, 4.0], "dx": 0.25}, "fluid": {"eta": 1.0, "c_s": 10.0},
       "time": {"t_end": 1.0}}


def _scene(*spheres, **extra):
    d = {**BOX, "spheres": list(spheres), **extra}
    return load_scene(d)


def test_fluid_inside_removed_and_shells_added():
    """No fluid particle within a of the centre; boundary shells of the expected count replace them."""
    sc = _scene({"centre": [2.0, 2.0, 2.0], "radius": 1.25})
    p = lattice.build_particles(sc, np.zeros(3), np.full(3, 4.0))
    fluid = p["kind"] == FLUID
    r = np.linalg.norm(p["x"][fluid] - 2.0, axis=1)
    assert r.min() > 1.25
    n_sites = 16**3
    inside = n_sites - fluid.sum()
    sites = (np.indices((16,) * 3).reshape(3, -1).T + 0.5) * 0.25
    assert inside == np.sum(np.linalg.norm(sites - 2.0, axis=1) <= 1.25)
    sph = p["kind"] == SPHERE
    assert sph.sum() > 0 and np.all(p["body"][sph] == 0)
    s = SphereSet(sc, np.zeros(3), np.full(3, 4.0), lattice.n_lattice_sites(sc))
    assert np.allclose(p["x"][sph] - 2.0, s.offsets_of(p["gid"][sph]))
    assert len(np.unique(p["gid"])) == len(p["gid"]) and p["gid"][sph].min() >= n_sites


def test_sphere_particles_split_over_subdomains_add_up():
    """Building per subdomain (as on several ranks) gives the same particles as building the whole box."""
    sc = _scene({"centre": [0.2, 2.0, 3.9], "radius": 1.0})  # wraps through x = 0 and z = L
    whole = lattice.build_particles(sc, np.zeros(3), np.full(3, 4.0))
    parts = [lattice.build_particles(sc, np.array([x0, 0, 0.0]), np.array([x1, 4, 4.0]))
             for x0, x1 in ((0, 1.3), (1.3, 2.9), (2.9, 4))]
    gid = np.sort(np.concatenate([q["gid"] for q in parts]))
    assert np.array_equal(gid, np.sort(whole["gid"]))
    assert np.all((whole["x"] >= 0) & (whole["x"] < 4.0))


def test_all_shells_keeps_deep_shells():
    """Only shells within r_cut of the surface are kept unless all_shells = true."""
    a = 1.5  # 6 dx: shells at 5.5 ... 0.5 dx; r_cut = 4 dx keeps 5.5, 4.5, 3.5, 2.5
    few = _scene({"centre": [2.0, 2.0, 2.0], "radius": a})
    every = _scene({"centre": [2.0, 2.0, 2.0], "radius": a, "all_shells": True})
    n = [(lattice.build_particles(s, np.zeros(3), np.full(3, 4.0))["kind"] == SPHERE).sum()
         for s in (few, every)]
    assert n[0] < n[1]
    # a filled sphere holds about its volume in dx^3 (the paper's counts): 4/3 pi 6^3 = 905
    assert n[1] == pytest.approx(4 / 3 * np.pi * 6**3, rel=0.02)


def test_prescribed_sphere_moves_and_places_particles():
    """A prescribed sphere translates and turns at its V and Omega; particles follow R + rot(q) r0."""
    sc = _scene({"centre": [2.0, 2.0, 2.0], "radius": 1.0, "motion": "prescribed", "velocity": [0.1, 0, 0],
                 "omega": [0, 0, 0.5]})
    s = SphereSet(sc, np.zeros(3), np.full(3, 4.0), lattice.n_lattice_sites(sc))
    for _ in range(10):
        s.kick(0.05)
        s.drift(0.1)
    assert np.allclose(s.centre[0], [2.1, 2.0, 2.0])
    s.offsets = np.array([[1.0, 0.0, 0.0]])  # one particle with offset (1, 0, 0), id first_gid
    x, v = np.zeros((1, 3)), np.zeros((1, 3))
    s.place(x, v, np.zeros(1, dtype=np.int32), np.array([s.first_gid]), np.array([0]))
    assert np.allclose(x[0], [2.1 + np.cos(0.5), np.sin(0.5) + 2.0, 2.0])
    assert np.allclose(v[0], [0.1 - 0.5 * np.sin(0.5), 0.5 * np.cos(0.5), 0.0])


def test_free_sphere_kick_uses_force_torque_and_external_force():
    """dV = dt (F + F_ext)/M and dOmega = dt T/I with M = rho_s 4/3 pi a^3, I = 2/5 M a^2."""
    sc = _scene({"centre": [2.0, 2.0, 2.0], "radius": 1.0, "density": 2.0, "force": [0, 0, -1.0]})
    s = SphereSet(sc, np.zeros(3), np.full(3, 4.0), lattice.n_lattice_sites(sc))
    s.set_force_torque(np.array([[1.0, 0, 0, 0, 0, 3.0]]))
    s.kick(0.5)
    M = 2.0 * 4 / 3 * np.pi
    assert np.allclose(s.velocity[0], [0.5 / M, 0, -0.5 / M])
    assert np.allclose(s.omega[0], [0, 0, 1.5 / (0.4 * M)])


def test_fixed_sphere_never_moves():
    sc = _scene({"centre": [2.0, 2.0, 2.0], "radius": 1.0, "motion": "fixed"})
    s = SphereSet(sc, np.zeros(3), np.full(3, 4.0), lattice.n_lattice_sites(sc))
    s.set_force_torque(np.ones((1, 6)))
    s.kick(1.0)
    s.drift(1.0)
    assert np.all(s.velocity == 0) and np.all(s.omega == 0) and np.allclose(s.centre, 2.0)


def test_local_force_torque_uses_minimum_image():
    """A force on a particle stored across the periodic boundary acts at its minimum-image arm."""
    sc = _scene({"centre": [0.1, 2.0, 2.0], "radius": 1.0})
    s = SphereSet(sc, np.zeros(3), np.full(3, 4.0), lattice.n_lattice_sites(sc))
    x = np.array([[3.6, 2.0, 2.0]])  # min image of (-0.5, 0, 0) from the centre
    f = np.array([[0.0, 1.0, 0.0]])
    ft = s.local_force_torque(x, f, np.zeros(1, dtype=np.int32), np.array([0]))
    assert np.allclose(ft[0], [0, 1, 0, 0, 0, -0.5])


def _rel_both(form, xa, xb, va, V, W, cap=0.5, floor=0.0):
    """(v_A - v_B, rotation-free pair velocity) of the sphere no-slip rule, sphere of radius 1 at 0."""
    f = np.asarray
    sph = SphereTable(np.zeros((1, 3)), np.ones(1), f([V], float), f([W], float), np.array([cap], float),
                      np.array([floor], float), np.array([form == "surface-point"]), np.ones(1, np.int64),
                      np.full(3, 10.0),
                      np.ones(3, np.bool_), 0.0, 0.0)
    out = np.array(sphere_relative_velocity(f(xa, float), f(xb, float), f(va, float), sph, 0))
    return out[:3], out[3:]


def _rel(form, xa, xb, va, V, W, cap=0.5):
    return _rel_both(form, xa, xb, va, V, W, cap)[0]


def test_noslip_forms_agree_without_rotation():
    """Both forms reduce to Morris's planar mirror about the tangent plane when Omega = 0."""
    xa, xb, va, V = [1.3, 0.2, 0.0], [0.7, 0.4, 0.1], [0.3, -0.2, 0.5], [0.1, 0.0, 0.0]
    n = np.array(xa) / np.linalg.norm(xa)
    da = np.linalg.norm(xa) - 1.0
    db = 1.0 - np.dot(xb, n)
    beta = 1 + min(db / da, 0.5)
    expect = beta * (np.array(va) - V)
    for form in ("rigid-frame", "surface-point"):
        assert np.allclose(_rel(form, xa, xb, va, V, [0, 0, 0]), expect)


def test_rigid_frame_is_force_free_in_corotation():
    """Fluid rotating rigidly with the sphere: v_A - v_B is the rigid Omega x (r_A - r_B), so the pair exerts
    no viscous force (e . v_AB = 0); the surface-point form gives a different, non-rigid velocity."""
    W = np.array([0.0, 0.0, 0.7])
    xa, xb = np.array([1.2, 0.3, 0.1]), np.array([0.6, -0.5, 0.2])
    va = np.cross(W, xa)
    rigid = np.cross(W, xa - xb)
    rf = _rel("rigid-frame", xa, xb, va, [0, 0, 0], W)
    sp = _rel("surface-point", xa, xb, va, [0, 0, 0], W)
    assert np.allclose(rf, rigid)
    e = (xa - xb) / np.linalg.norm(xa - xb)
    assert abs(np.dot(e, rf)) < 1e-14
    assert abs(np.dot(e, sp)) > 1e-3


def test_rotation_free_pair_velocity_is_the_mirrored_relative_velocity():
    """The velocity Morris's viscous form uses at a sphere (issue 11): (1 + ratio)(v_A - u(r_A)), i.e.
    v_A - v_B without the rigid rotation Omega x (r_A - r_B) across the pair; zero in rigid co-rotation,
    uncapped (ratio = d_B / max(d_A, floor)) in the default model."""
    W, V = np.array([0.1, -0.3, 0.7]), np.array([0.2, 0.0, -0.1])
    xa, xb = np.array([1.2, 0.3, 0.1]), np.array([0.6, -0.5, 0.2])
    va = np.array([0.3, -0.2, 0.5])
    full, q = _rel_both("rigid-frame", xa, xb, va, V, W, cap=np.inf, floor=0.5)
    n = xa / np.linalg.norm(xa)
    ratio = (1.0 - np.dot(xb, n)) / max(np.linalg.norm(xa) - 1.0, 0.5)
    w = va - (V + np.cross(W, xa))
    assert np.allclose(q, (1 + ratio) * w)
    assert np.allclose(full, q + np.cross(W, xa - xb))
    full, q = _rel_both("rigid-frame", xa, xb, V + np.cross(W, xa), V, W, cap=np.inf, floor=0.5)
    assert np.allclose(q, 0.0, atol=1e-15) and np.allclose(full, np.cross(W, xa - xb))


def test_penetrated_fluid_particle_sees_rigid_velocity():
    W, V = np.array([0.0, 0.0, 0.7]), np.array([0.2, 0.0, 0.0])
    xa, xb = np.array([0.9, 0.0, 0.0]), np.array([0.5, 0.3, 0.0])
    va = np.array([1.0, 1.0, 1.0])
    for form in ("rigid-frame", "surface-point"):
        assert np.allclose(_rel(form, xa, xb, va, V, W), va - (V + np.cross(W, xb)))


def test_sphere_force_sums_match_fluid_reaction_at_rest():
    """Fluid at rest around a fixed sphere (the authors' "rings" shells) in a periodic box: the SPH sphere
    force is ~0 (pressure balances), and the force on the sphere equals minus the boundary forces on the
    fluid (momentum conservation)."""
    sc = _scene({"centre": [2.0, 2.0, 2.0], "radius": 1.0, "motion": "fixed", "shells": "rings"})
    sim = Simulation(sc, MPI.COMM_SELF)
    sim.initialise()
    fluid = sim.fluid_mask()
    total_fluid = sim.mass * sim.p["a"][fluid].sum(axis=0)
    assert np.allclose(total_fluid + sim.spheres.force[0], 0.0, atol=1e-9 * np.abs(total_fluid).max() + 1e-12)
    # nearly symmetric lattice and shells (rings with odd point counts are not mirror-symmetric): the net
    # force is tiny against the background pressure force on a hemisphere, P0 pi a^2, P0 = c^2 (rho - rho0)
    p0_area = sc.fluid.c_s**2 * (sc.fluid.rho - sc.fluid.rho0) * np.pi
    assert np.abs(sim.spheres.force).max() < 1e-5 * p0_area
    assert np.abs(sim.spheres.torque).max() < 1e-5 * p0_area


def test_fibonacci_sphere_force_relaxes_at_rest():
    """The same fixed sphere on the default "fibonacci" shells, which have no mirror symmetry: on the
    unrelaxed lattice the force is 1.05e-3 P0 pi a^2 (docs/validation.md), but a fixed body at hydrostatic
    rest feels no net force, so after 500 steps (t = 4.2, 4 a^2/nu) it is below the rings' 1e-5 P0 pi a^2
    (measured 3.2e-6), and momentum stays exact. The static torque (3.7e-5 P0 pi a^3 at 500 steps, slowly
    decaying; rings: 0 by symmetry) must stay below 1e-4 P0 pi a^3: it would turn a free sphere at
    T / (8 pi eta a^3) < 1.3e-4 here, about 1e-4 of a unit shear rate."""
    sc = _scene({"centre": [2.0, 2.0, 2.0], "radius": 1.0, "motion": "fixed"})
    assert sc.spheres[0].shells == "fibonacci"
    sim = Simulation(sc, MPI.COMM_SELF)
    sim.initialise()
    p0_area = sc.fluid.c_s**2 * (sc.fluid.rho - sc.fluid.rho0) * np.pi
    assert np.abs(sim.spheres.force).max() > 1e-4 * p0_area  # the unrelaxed lattice's force (see above)
    while sim.step_count < 500:
        sim.step()
    fluid = sim.fluid_mask()
    total_fluid = sim.mass * sim.p["a"][fluid].sum(axis=0)
    assert np.allclose(total_fluid + sim.spheres.force[0], 0.0, atol=1e-9 * np.abs(total_fluid).max() + 1e-12)
    assert np.abs(sim.spheres.force).max() < 1e-5 * p0_area
    assert np.abs(sim.spheres.torque).max() < 1e-4 * p0_area


def test_kernel_cache_key_covers_inlined_helpers(tmp_path):
    """The numba cache directory changes when any file with numba code changes (numba alone would not
    notice an edit to an inlined helper such as physics/noslip.py), and not for other files."""
    from sphve._kernel_cache import source_hash

    (tmp_path / "physics").mkdir()
    helper = tmp_path / "physics" / "noslip.py"
    helper.write_text("from numba import njit\n")
    other = tmp_path / "cli.py"
    other.write_text("print('hello')\n")
    key = source_hash(tmp_path)
    other.write_text("print('changed')\n")
    assert source_hash(tmp_path) == key
    helper.write_text("from numba import njit\n# edited\n")
    assert source_hash(tmp_path) != key



def _pair_at_rest(boundary_pressure, steps, gap=0.05):
    """Two fixed spheres (a = 1 = 4 dx) a gap of ``gap`` a apart in a periodic 6 x 4 x 4 box of a stiff fluid
    at rest (c_s = 4, rho0 = 0.9 rho: P0 = 1.6), ``steps`` steps towards hydrostatic rest; returns the
    simulation and P0 pi a^2."""
    d = {"domain": {"size": [6.0, 4.0, 4.0], "dx": 0.25},
         "fluid": {"eta": 1.0, "c_s": 4.0, "boundary_pressure": boundary_pressure},
         "spheres": [{"centre": [2.0 - gap / 2, 2.0, 2.0], "radius": 1.0, "motion": "fixed"},
                     {"centre": [4.0 + gap / 2, 2.0, 2.0], "radius": 1.0, "motion": "fixed"}],
         "time": {"t_end": 100.0}}
    sc = load_scene(d)
    sim = Simulation(sc, MPI.COMM_SELF)
    sim.initialise()
    while sim.step_count < steps:
        sim.step()
    return sim, sc.fluid.c_s**2 * (sc.fluid.rho - sc.fluid.rho0) * np.pi


def test_balanced_background_pressure_leaves_no_static_pull_across_a_dry_gap():
    """Reference: a uniform pressure exerts no net force on a closed body, so two spheres at rest in a fluid
    at rest feel none (hydrostatics; lubrication and repulsion act on motion and contact only). No fluid
    particle fits in a 0.05 a (0.2 dx) gap: with the paper's "absolute" form the background pressure P0
    acts on the wetted sides only and pulls the pair together (0.12 P0 pi a^2 after 300 steps, 0.099 after
    900, 0.093 after 1500; docs/validation.md); fluid.boundary_pressure = "balanced" must bring it below
    1e-2 P0 pi a^2 after 900 steps (measured 7.5e-3, falling: 1.9e-3 at 1500) and keep the total momentum
    exact (the solid-solid pairs are equal and opposite)."""
    sim, p0_area = _pair_at_rest("balanced", 900)
    f = sim.spheres.force[:, 0] / p0_area
    assert np.abs(f).max() < 1e-2, f
    fluid = sim.fluid_mask()
    total = sim.mass * sim.p["a"][fluid].sum(axis=0) + sim.spheres.force.sum(axis=0)
    assert np.abs(total).max() < 1e-9 * sim.mass * np.abs(sim.p["a"][fluid]).sum()
    ref, _ = _pair_at_rest("absolute", 300)
    pull = ref.spheres.force[:, 0] / p0_area
    assert pull[0] > 0.05 and pull[1] < -0.05, pull  # the paper's pull: the test tells the two apart


def test_balanced_background_pressure_leaves_a_single_sphere_unchanged():
    """With no other solid within r_cut of its surface a sphere's forces are the paper's, bit for bit (the
    solid-solid pairs are only evaluated for spheres near another solid)."""
    out = {}
    for form in ("absolute", "balanced"):
        sc = _scene({"centre": [2.0, 2.0, 2.0], "radius": 1.0, "motion": "fixed"},
                    fluid={"eta": 1.0, "c_s": 10.0, "boundary_pressure": form})
        sim = Simulation(sc, MPI.COMM_SELF)
        sim.initialise()
        sim.step()
        out[form] = sim.spheres.force.copy()
    assert np.array_equal(out["absolute"], out["balanced"])
