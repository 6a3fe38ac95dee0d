"""Lees-Edwards shear in sphve: scene checks, the start profile, the stress rows and `sphve post`'s rheometer.

References: the imposed linear profile v_x = rate (z - L/2) (shear.start = "linear"); the Newtonian shear
stress eta rate (Morris's viscous form measures it within 1%: lees-edwards-newtonian); an unsheared fluid at
rest has no shear stress.
"""

import os

import numpy as np
import pytest
from mpi4py import MPI

from sphve.analysis import post
from sphve.core.simulation import Simulation
from sphve.run.runner import run_scene
from sphve.scene import SceneError, load_scene
from sphve.validation.suspension_cases import static_sphere_stress

SMALL = ["domain.size=[0.3, 0.3, 0.3]"]


def test_shear_scene_checks():
    with pytest.raises(SceneError, match="shear.rate = 1.0 with \\[walls\\]"):
        load_scene("couette-startup", ["shear.rate=1.0"])
    with pytest.raises(SceneError, match="suspension.phi = 0.6"):
        load_scene("bulk-shear-newtonian", ["suspension={phi=0.6, radius=0.05}"])
    with pytest.raises(SceneError, match="domain.dims = \\[2, 1, 1\\] splits x"):
        load_scene("bulk-shear-newtonian", ["domain.dims=[2, 1, 1]"])
    with pytest.raises(SceneError, match="shear.rate"):
        load_scene("bulk-shear-newtonian", ["shear.rate=0.0"])
    with pytest.raises(SceneError, match="shear.start"):
        load_scene("bulk-shear-newtonian", ["shear.start='moving'"])


def test_linear_start_and_rest_start():
    sim = Simulation(load_scene("bulk-shear-newtonian", SMALL), MPI.COMM_SELF)
    x, v = sim.p["x"], sim.p["v"]
    np.testing.assert_allclose(v[:, 0], 1.0 * (x[:, 2] - 0.15), atol=1e-14)
    assert np.all(v[:, 1:] == 0)
    rest = Simulation(load_scene("bulk-shear-newtonian", SMALL + ["shear.start='rest'"]), MPI.COMM_SELF)
    assert np.all(rest.p["v"] == 0)
    assert sim.decomp.shear is not None and sim.decomp.shear.rate == 1.0


def test_stress_rows_and_rheology_post(tmp_path):
    """A short run writes stress/* rows; their sigma_zx is eta rate on the linear profile (2%: a few steps,
    before the lattice's pressure anisotropy averages out), the other parts vanish for a Newtonian fluid
    (no polymer part) and `post.rheology` reads eta_r from them."""
    scene = load_scene("bulk-shear-newtonian", SMALL + ["output.bodies_every=10"])
    run_scene(scene, MPI.COMM_SELF, out_dir=str(tmp_path), max_steps=40, log=False)
    main = os.path.join(tmp_path, scene.output.file)
    obs = post.read_observables(post.bodies_file_of(main))
    parts = [obs[f"stress/{k}"] for k in ("kinetic", "pressure", "viscous", "polymer")]
    np.testing.assert_allclose(sum(parts), obs["stress/total"], atol=1e-15)
    assert np.all(obs["stress/polymer"] == 0)
    assert np.all(obs["stress/stresslet"] == 0) and np.all(obs["stress/particle"] == 0)  # no spheres
    eta = scene.fluid.eta
    np.testing.assert_allclose(obs["stress/total"][:, 2, 0], eta * scene.shear.rate, rtol=0.02)
    r = post.rheology(main)
    assert len(r["time"]) == 5 and r["eta_r"]["blocks"] >= 2
    assert r["eta_r"]["mean"] == pytest.approx(1.0, abs=0.02)
    png = os.path.join(tmp_path, "rh.png")
    post.rheology_plot(main, png)
    assert os.path.getsize(png) > 1000


def test_unsheared_box_has_no_shear_stress():
    """A box without shear, at rest on the unjittered cubic lattice: by its symmetry sigma_zx is round-off
    (a jittered lattice has a small structural anisotropy of its own, ~1e-6 of the pressure)."""
    scene = load_scene("periodic-box-oldroyd-b", ["fluid.beta=0.0", "fluid.viscous_form='morris'",
                                                  "domain.jitter=0.0"])
    sim = Simulation(scene, MPI.COMM_SELF)
    sim.initialise()
    s = sim.stress()
    assert abs(s["total"][2, 0]) < 1e-10 * max(1.0, abs(s["total"][0, 0]))


def _one_sphere(z):
    """A free sphere (a/dx = 2.5) on the affine motion at height z in the Newtonian bulk-shear box, at
    Morris's dt (factor 1): the test's 30 steps then end at t = 0.024, where its rotation check was set (at
    the default model's 2 x the sound limit they end at 0.049, Omega_y 0.613: it still rises there, to
    0.62 at t = 0.07, at either dt; time, not dt, moves it)."""
    from sphve.core.timestep import factor_overrides

    over = ["domain.jitter=0.0", f"spheres=[{{centre=[0.25, 0.25, {z}], radius=0.0625}}]",
            *factor_overrides(1)]
    return Simulation(load_scene("bulk-shear-newtonian", over), MPI.COMM_SELF)


def test_sphere_across_the_shear_boundary_sees_the_same_flow():
    """Reference: Lees-Edwards shear is invariant under a shift by L_z/2 along z with a Galilean boost by
    -rate L_z/2 along x (the shift is 10 dx: the lattice maps onto itself). A sphere straddling the shear
    boundary (z = 0: half its boundary particles, their ghosts and its centre image across it) must feel the
    force and torque of the same sphere in mid-box (z = L_z/2), step after step, and keep the same velocity
    relative to the affine flow."""
    mid, edge = _one_sphere(0.25), _one_sphere(0.0)
    for _ in range(30):
        mid.step()
        edge.step()
    a, b = mid.spheres, edge.spheres
    scale = np.abs(a.force).max()
    assert scale > 0
    np.testing.assert_allclose(b.force, a.force, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(b.torque, a.torque, rtol=0, atol=1e-9 * np.abs(a.torque).max())
    def peculiar(s):  # V - u(R); the edge sphere may have wrapped to the top (its V_x then rose by the jump)
        return s.velocity - np.array([[1.0 * (s.centre[0, 2] - 0.25), 0.0, 0.0]])

    np.testing.assert_allclose(peculiar(b), peculiar(a), rtol=0, atol=1e-10)
    np.testing.assert_allclose(b.omega, a.omega, rtol=0, atol=1e-10)
    assert abs(a.omega[0, 1] - 0.5) < 0.1  # it turns with the flow's vorticity / 2


@pytest.mark.parametrize("tilt", [0.0, 0.7, 1.05])
def test_background_pressure_leaves_no_anisotropic_stress_on_a_sphere(tilt):
    """Reference: a uniform pressure exerts an isotropic stress, p (1 - phi) I from the fluid and p phi I
    from the sphere. A sphere (the default "fibonacci" shells) in a fluid at rest (rate 1e-9: no viscous or
    polymer stress to speak of) at the background pressure p_0 = c_s^2 (rho - rho0) = 10, turned by 0, 0.7
    or 1.05 rad about y: sigma_zx, N1 and N2 stay below 1e-3 p_0 phi (measured: 2.6e-4 at most). The
    "rings" placement leaves 1.7e-2 p_0 phi, turning with the sphere
    (scripts/studies/sphere_static_stress.py)."""
    assert load_scene("bulk-shear-newtonian", ["spheres=[{centre=[0.25, 0.25, 0.25], radius=0.1}]"]).spheres[
        0].shells == "fibonacci"
    T = static_sphere_stress(tilt)
    phi = 4 / 3 * np.pi * 0.1**3 / 0.5**3
    p0 = -np.trace(T) / 3
    assert 8 < p0 < 12
    scale = 1e-3 * p0 * phi
    assert abs(T[2, 0]) < scale and abs(T[0, 2]) < scale, T
    assert abs(T[0, 0] - T[2, 2]) < scale and abs(T[2, 2] - T[1, 1]) < scale, T


def test_a_sphere_at_rest_has_an_isotropic_stresslet():
    """Reference: a fluid at rest at a uniform pressure exerts an isotropic stress on the sphere, so the
    stresslet part (the fluid-sphere pairs' share, the mean fluid pressure's exact p phi I taken out) has
    no anisotropic part beyond the discretisation's 1e-3 p_0 phi of the test above (same set-up, tilt 0.7).
    Its isotropic part is not zero: the fluid next to the shells sits off the mean pressure (measured
    0.26 p_0 phi here), the offset the rheometer's particle pressure takes out as its rest value. No sphere
    pairs: the particle stress is the stresslet."""
    parts = static_sphere_stress(0.7, part=None)
    T, S, P = parts["total"], parts["stresslet"], parts["particle"]
    phi = 4 / 3 * np.pi * 0.1**3 / 0.5**3
    scale = 1e-3 * (-np.trace(T) / 3) * phi
    dev = S - np.trace(S) / 3 * np.eye(3)
    assert scale > 0 and np.abs(dev).max() < scale, S
    np.testing.assert_array_equal(P, S)


def test_ring_shells_leave_an_anisotropic_static_stress():
    """Reference: the same set-up with the authors' "rings" (model = "paper") at tilt 0: the rings about z
    give N1 = -N2 = +0.0055 = 1.7e-2 p_0 phi (docs/validation.md), so the test above can tell them apart."""
    T = static_sphere_stress(0.0, shells="rings")
    scale = 1e-3 * (-np.trace(T) / 3) * 4 / 3 * np.pi * 0.1**3 / 0.5**3
    assert T[0, 0] - T[2, 2] > 10 * scale and T[2, 2] - T[1, 1] < -10 * scale, T


def test_reversed_shear_brings_a_sphere_and_the_fluid_back():
    """`Simulation.reverse_shear` (rate -> -rate with a continuous image offset, every velocity and spin
    reversed): Stokes flow retraces itself, so after n steps forward and n back a free sphere near the shear
    boundary (its fluid neighbours reach across it) and the fluid return to their start; what is left is
    the irreversibility of the step and of inertia, here below 1% of the distance they travelled
    (bulk-shear-newtonian, a/dx 2.5, Re = rate a^2/nu ~ 0.04; the fluid's median particle)."""
    sim = _one_sphere(0.125)
    s = sim.spheres
    sim.initialise()

    def state():
        n = sim.n_owned
        fl = sim.fluid_mask()[:n]
        order = np.argsort(sim.p["gid"][:n][fl])
        return s.centre[0].copy(), sim.p["x"][:n][fl][order].copy()

    c0, x0 = state()
    for _ in range(15):
        sim.step()
    c1, x1 = state()
    sim.reverse_shear()
    assert sim.decomp.shear.rate == -1.0 and s.jump == -sim.decomp.length[2]
    for _ in range(15):
        sim.step()
    c2, x2 = state()
    box = sim.decomp.length

    def dist(a, b):  # minimum image (a particle that crossed z is off by the offset: the median drops it)
        d = a - b
        d -= box * np.round(d / box)
        return np.linalg.norm(d, axis=-1)

    travel_sphere, travel_fluid = dist(c1, c0), float(np.median(dist(x1, x0)))
    back_sphere, back_fluid = dist(c2, c0), float(np.median(dist(x2, x0)))
    print(travel_sphere, back_sphere, travel_fluid, back_fluid)
    assert travel_sphere > 0 and back_sphere < 0.01 * travel_sphere
    assert back_fluid < 0.01 * travel_fluid
