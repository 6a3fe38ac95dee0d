"""The calibrated normal lubrication (lubrication.form = "calibrated", issue 28 part 3): the effective
cut-off sigma(s) of a table, its taper, and the law built on it. References: the shifted law of physics.md
4.1/4.4 written out here, evaluated at the table's sigma."""

import math

import numpy as np
import pytest

from sphve.bodies import calibration
from sphve.physics.shortrange import (
    ShortRangeCoef,
    effective_cutoff,
    lubrication_sphere,
    lubrication_wall,
    taper,
)
from sphve.scene import load_scene
from sphve.terms.short_range import coefficients, lubrication_reach

DX = 0.25
GAPS = np.array([0.02, 0.1, 0.5, 1.0, 2.0]) * DX
SIGMAS = np.array([0.3, 0.45, 0.9, 1.3, 2.0]) * DX
K = ShortRangeCoef(eta=2.0, cut_n=0.5, cut_t=0.125, s_min=1e-5, lub_walls=True, rep_force=0.0, tau=50.0,
                   rep_cut=5.0, rep_s_min=1e-6, rep_walls=False, calibrated=True, pair_s=GAPS,
                   pair_sig=SIGMAS, wall_s=GAPS, wall_sig=SIGMAS * 1.5, taper0=2.0 * DX, taper1=2.5 * DX)


def test_effective_cutoff_interpolates_and_holds_its_ends():
    assert effective_cutoff(0.001, GAPS, SIGMAS) == SIGMAS[0]  # a constant shift below the table
    mid = 0.5 * (GAPS[1] + GAPS[2])
    assert effective_cutoff(mid, GAPS, SIGMAS) == pytest.approx(0.5 * (SIGMAS[1] + SIGMAS[2]), rel=1e-14)
    assert effective_cutoff(3.0 * DX, GAPS, SIGMAS) == 3.0 * DX  # above the table: sigma = s, no correction
    assert effective_cutoff(GAPS[-1] - 1e-9, GAPS, SIGMAS) >= GAPS[-1] - 1e-9  # never below s


def test_taper_is_smooth_and_bounded():
    assert taper(0.1, 0.5, 0.625) == 1.0 and taper(0.7, 0.5, 0.625) == 0.0
    assert taper(0.5625, 0.5, 0.625) == pytest.approx(0.5, abs=1e-14)
    xs = np.linspace(0.5, 0.625, 51)
    t = np.array([taper(x, 0.5, 0.625) for x in xs])
    assert np.all(np.diff(t) <= 0) and t[0] == 1.0 and t[-1] == 0.0


def test_calibrated_law_is_the_shifted_law_at_sigma():
    a = 1.0
    for s in (0.001, 0.01, 0.05, 0.2):
        sig = effective_cutoff(s, GAPS, SIGMAS)
        w = taper(s, K.taper0, K.taper1)
        f, g = lubrication_sphere(s, a, a, K)
        f_ref = -6 * math.pi * 2.0 * w * (a * a / 4 * (1 / s - 1 / sig) + 9 * a / 40 * math.log(sig / s))
        assert f == pytest.approx(f_ref, rel=1e-12) and f <= 0.0
        sig_w = effective_cutoff(s, GAPS, SIGMAS * 1.5)
        fw, _ = lubrication_wall(s, a, K)
        fw_ref = -6 * math.pi * 2.0 * a * w * (a * (1 / s - 1 / sig_w) + 0.2 * math.log(sig_w / s))
        assert fw == pytest.approx(fw_ref, rel=1e-12) and fw <= 0.0
    # without a tangential table the tangential mode keeps its shifted cut-off
    s = 0.05
    g_ref = -6 * math.pi * 2.0 * a / 6 * math.log(0.125 / s)
    assert lubrication_sphere(s, a, a, K)[1] == pytest.approx(g_ref, rel=1e-13)
    assert lubrication_sphere(2.6 * DX, a, a, K) == (0.0, 0.0)  # beyond the taper


def test_calibrated_tangential_law_is_the_log_law_at_sigma_t():
    """With a sigma_t table both the pair and the wall tangential resistances are the shifted log laws of
    physics.md 4.1/4.4 at sigma_t(s), under the normal mode's taper."""
    kt = K._replace(tan_s=GAPS, tan_sig=SIGMAS * 2.0)
    a = 1.0
    for s in (0.001, 0.01, 0.05, 0.2, 0.55):
        sig = effective_cutoff(s, GAPS, SIGMAS * 2.0)
        w = taper(s, K.taper0, K.taper1)
        g = lubrication_sphere(s, a, a, kt)[1]
        gw = lubrication_wall(s, a, kt)[1]
        assert g == pytest.approx(-6 * math.pi * 2.0 * w * a / 6 * math.log(sig / s), rel=1e-12, abs=1e-300)
        assert gw == pytest.approx(-6 * math.pi * 2.0 * a * w * 8 / 15 * math.log(sig / s), rel=1e-12,
                                   abs=1e-300)
        assert g <= 0.0 and gw <= 0.0
        assert lubrication_sphere(s, a, a, kt)[0] == lubrication_sphere(s, a, a, K)[0]  # normal unchanged
    assert lubrication_wall(2.6 * DX, a, kt) == (0.0, 0.0)


def _pair_scene(form=None, model="sphve", cs=1.0):
    d = {"name": "pair", "model": model, "domain": {"size": [6.0] * 3, "dx": DX},
         "fluid": {"eta": 1.0, "c_s": cs}, "time": {"t_end": 1.0},
         "spheres": [{"centre": [2.0, 3.0, 3.0], "radius": 1.0, "force": [0.94, 0, 0]},
                     {"centre": [4.2, 3.0, 3.0], "radius": 1.0, "force": [-0.94, 0, 0]}]}
    if form:
        d["lubrication"] = {"form": form}
    return load_scene(d)


def test_presets_and_scene_key():
    assert _pair_scene().lubrication.form == "calibrated"
    assert _pair_scene(model="paper").lubrication.form == "shifted"
    assert _pair_scene("shifted").lubrication.form == "shifted"
    with pytest.raises(ValueError, match="lubrication.form"):
        _pair_scene("tabulated")


def test_coefficients_take_the_shipped_table_and_reach_its_taper():
    k = coefficients(_pair_scene())
    data = calibration.load()
    assert k.calibrated and k.taper1 == pytest.approx(data["taper_dx"][1] * DX)
    assert lubrication_reach(k) == pytest.approx(max(k.taper1, k.cut_n))
    assert np.all(np.diff(k.pair_s) > 0) and np.all(k.pair_sig >= k.pair_s - 1e-15)
    # the shipped tangential table (a sphere sliding along a wall): sigma_t >= s, increasing gaps
    assert k.tan_s.shape[0] >= 5 and np.all(np.diff(k.tan_s) > 0) and np.all(k.tan_sig >= k.tan_s - 1e-15)
    assert not coefficients(_pair_scene("shifted")).calibrated


def test_outside_the_calibrated_range_warns():
    with pytest.warns(UserWarning, match="outside the calibrated conditions"):
        coefficients(_pair_scene(cs=100.0))  # Ma and P0 a/(eta U) far from every table's


@pytest.mark.parametrize("pair", [False, True])
def test_slide_scenes_put_the_gap_and_the_motion_where_the_references_assume(pair):
    """The sliding scenes of the tangential calibration and its pair check (shortrange_cases.slide_scene):
    the surface gap is the requested one, the motion is along x perpendicular to the line of centres (the
    wall normal z), without rotation, and the pair's velocities are opposite (Y11A - Y12A;
    GCB for the wall)."""
    from sphve.validation.shortrange_cases import slide_scene

    d, u = slide_scene(4, 10.0, 10.0, 0.2, pair=pair)
    scene = load_scene(d)
    sp = scene.spheres
    if pair:
        assert scene.walls == ()  # a periodic cube
        (c0, c1) = (np.asarray(s.centre) for s in sp)
        assert np.linalg.norm(c1 - c0) - 2.0 == pytest.approx(0.2)
        assert np.allclose((c1 - c0)[:2], 0.0)  # the line of centres is z
        assert np.allclose(sp[0].velocity, [u, 0, 0]) and np.allclose(sp[1].velocity, [-u, 0, 0])
    else:
        assert [w.normal for w in scene.walls] == ["z"]
        assert len(sp) == 1 and sp[0].centre[2] - 1.0 == pytest.approx(0.2)
        assert np.allclose(sp[0].velocity, [u, 0, 0])
    assert all(s.motion == "prescribed" and not np.any(s.omega) for s in sp)
    assert not scene.lubrication.enabled  # what SPH alone resists
