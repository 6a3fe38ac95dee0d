"""Unit tests for the scene layer: schema, defaults, one-line error messages, overrides and round trip."""

import dataclasses
import math

import pytest

from sphve.scene import (
    Domain,
    Fluid,
    Output,
    Scene,
    SceneError,
    Sphere,
    Time,
    Walls,
    apply_overrides,
    builtin_scenes,
    load_scene,
    scene_to_dict,
)


def minimal() -> dict:
    """A small valid fully periodic scene as a raw dict, for tests to perturb."""
    return {
        "domain": {"size": [0.4, 0.4, 0.4], "dx": 0.05},
        "fluid": {"eta": 1.0, "c_s": 10.0},
        "time": {"t_end": 1.0},
    }


def with_walls(**walls) -> dict:
    """``minimal()`` with a [walls] table holding ``walls``."""
    data = minimal()
    data["walls"] = walls
    return data


def error(source, overrides=()) -> str:
    """Load ``source`` expecting a SceneError; return its message after checking it is one line."""
    with pytest.raises(SceneError) as info:
        load_scene(source, overrides)
    message = str(info.value)
    assert "\n" not in message
    return message


# --- the built-in example -------------------------------------------------------------------------------


EXAMPLE = """
name = "couette-startup"
description = "Impulsively started plane Couette flow of an Oldroyd-B fluid between walls moving at -V and +V"
[domain]
size = [0.4, 0.4, 1.0]
dx = 0.05
[fluid]
rho = 1.0
eta = 1.0
beta = 0.9
relaxation_time = 0.5
c_s = 10.0
[walls]
normal = "z"
velocity_low = [-1.0, 0.0, 0.0]
velocity_high = [1.0, 0.0, 0.0]
[time]
t_end = 2.0
[output]
every = 0.2
"""


def test_file_values_and_defaults(tmp_path):
    # a scene file like the built-in Couette start-up (written here so that tuning the built-in
    # does not change this test); unset keys take their documented defaults
    path = tmp_path / "couette.toml"
    path.write_text(EXAMPLE)
    scene = load_scene(path)
    assert scene.name == "couette-startup"
    assert scene.description.startswith("Impulsively started plane Couette flow")
    assert scene.domain.size == (0.4, 0.4, 1.0) and scene.domain.dx == 0.05
    assert scene.domain.r_cut == 4.0 and scene.domain.jitter == 0.0 and scene.domain.seed == 12345
    assert scene.domain.layout == "auto" and scene.domain.dims is None
    assert scene.domain.cells == (8, 8, 20)
    fluid = scene.fluid
    assert (fluid.rho, fluid.eta, fluid.beta, fluid.relaxation_time, fluid.c_s) == (1.0, 1.0, 0.9, 0.5, 10.0)
    assert fluid.eta_s == pytest.approx(0.1) and fluid.eta_p == pytest.approx(0.9) and fluid.polymer
    assert fluid.rho0 == pytest.approx(0.9) and fluid.body_force == (0.0, 0.0, 0.0)
    assert scene.walls == (Walls(
        normal="z", velocity_low=(-1.0, 0.0, 0.0), velocity_high=(1.0, 0.0, 0.0), layers=5
    ),)
    assert scene.periodic == (True, True, False)
    # the automatic dt's factors come from the model (issue 31: sound 2, the others 1.25)
    assert scene.time == Time(t_end=2.0, sound_factor=2.0, viscous_factor=1.25, polymer_factor=1.25,
                              acceleration_factor=1.25)
    assert scene.output == Output(every=0.2)


def test_builtin_listing_has_description_first_line():
    scenes = builtin_scenes()
    assert scenes["couette-startup"].startswith("Impulsively started")
    assert all("\n" not in text for text in scenes.values())


@pytest.mark.parametrize("name", sorted(builtin_scenes()))
def test_every_builtin_loads_and_round_trips(name):
    scene = load_scene(name)
    assert load_scene(scene_to_dict(scene)) == scene


def test_builtin_scene_file_by_path_uses_stem_as_default_name(tmp_path):
    path = tmp_path / "my-run.toml"
    path.write_text(
        "[domain]\nsize = [0.4, 0.4, 0.4]\ndx = 0.05\n[fluid]\neta = 2\nc_s = 5\n[time]\nt_end = 3\n"
    )
    scene = load_scene(path)
    assert scene.name == "my-run" and scene.description == ""
    assert load_scene(str(path)) == scene


def test_defaults_of_minimal_scene():
    scene = load_scene(minimal())
    assert scene.walls == () and scene.periodic == (True, True, True)
    assert scene.fluid.beta == 0.0 and not scene.fluid.polymer and scene.fluid.eta_s == 1.0
    assert scene.fluid.rho0 == pytest.approx(0.9)
    assert scene.output.every == pytest.approx(0.1) and scene.output.log_every == 100
    assert scene.output.file == "sphve.h5"
    assert scene.time.dt == 0.0 and scene.time.force_dt is False and scene.time.max_steps == 0
    assert isinstance(scene.domain.size, tuple) and isinstance(scene.fluid.eta, float)


def test_input_dict_is_not_mutated_by_overrides():
    data = minimal()
    load_scene(data, ["fluid.eta=3", "walls.normal=z"])
    assert data == minimal()


# --- error messages -------------------------------------------------------------------------------------


def test_unknown_key_suggests_close_match():
    data = minimal()
    data["fluid"]["bta"] = 0.5
    assert error(data) == "unknown key 'fluid.bta'; did you mean 'fluid.beta'?"


def test_unknown_table_suggests_close_match():
    data = minimal()
    data["fluids"] = {}
    assert error(data) == "unknown key 'fluids'; did you mean 'fluid'?"


def test_unknown_key_without_close_match_lists_valid_keys():
    data = minimal()
    data["time"]["zzzzzz"] = 1
    message = error(data)
    assert message.startswith("unknown key 'time.zzzzzz'; valid keys:") and "t_end" in message


def test_missing_required_key():
    data = minimal()
    del data["domain"]["dx"]
    assert error(data) == "missing required key 'domain.dx'"


def test_missing_required_table():
    data = minimal()
    del data["time"]
    assert "time" in error(data)


@pytest.mark.parametrize(
    ("table", "key", "value", "expected"),
    [
        ("fluid", "rho", "abc", "fluid.rho = 'abc' has type str; expected a number"),
        ("fluid", "eta", True, "fluid.eta = True has type bool; expected a number"),
        ("domain", "seed", 1.0, "domain.seed = 1.0 has type float; expected an integer"),
        ("time", "force_dt", 1, "time.force_dt = 1 has type int; expected a boolean"),
        ("domain", "layout", 3, "domain.layout = 3 has type int; expected a string"),
        ("domain", "size", [1.0, 2.0], "domain.size = [1.0, 2.0] must be a list of 3 numbers"),
        ("domain", "size", 1.0, "domain.size = 1.0 must be a list of 3 numbers"),
        ("fluid", "body_force", [1, "a", 0], "fluid.body_force = [1, 'a', 0] must be a list of 3 numbers"),
        ("domain", "dims", [1, 2.0, 1], "domain.dims = [1, 2.0, 1] must be a list of 3 integers"),
        ("fluid", "c_s", float("inf"), "fluid.c_s = inf is not a finite number"),
    ],
)
def test_wrong_type(table, key, value, expected):
    data = minimal()
    data[table][key] = value
    assert error(data).startswith(expected)


def test_int_accepted_for_float():
    data = minimal()
    data["fluid"]["eta"] = 2
    fluid = load_scene(data).fluid
    assert fluid.eta == 2.0 and isinstance(fluid.eta, float)


def test_table_of_wrong_type():
    data = minimal()
    data["fluid"] = 3
    assert error(data) == "fluid = 3 has type int; expected a table"


@pytest.mark.parametrize(
    ("table", "key", "value", "expected"),
    [
        ("fluid", "beta", 1.2, "fluid.beta = 1.2 is out of range: must be in [0, 1)"),
        ("fluid", "beta", 1.0, "fluid.beta = 1.0 is out of range: must be in [0, 1)"),
        ("fluid", "eta", -1.0, "fluid.eta = -1.0 is out of range: must be > 0"),
        ("fluid", "rho", 0, "fluid.rho = 0.0 is out of range: must be > 0"),
        ("fluid", "c_s", 0, "fluid.c_s = 0.0 is out of range"),
        ("fluid", "rho0", 1.5, "fluid.rho0 = 1.5 is out of range"),
        ("fluid", "rho0", 0.0, "fluid.rho0 = 0.0 is out of range"),
        ("domain", "r_cut", 1.5, "domain.r_cut = 1.5 is out of range: must be >= 2 (in units of dx)"),
        ("domain", "jitter", 0.5, "domain.jitter = 0.5 is out of range"),
        ("domain", "seed", -1, "domain.seed = -1 is out of range"),
        ("domain", "layout", "cube", "domain.layout = 'cube' is out of range: must be one of 'auto', 'slab'"),
        ("domain", "dims", [2, -1, 0], "domain.dims = [2, -1, 0] is out of range"),
        ("domain", "dx", 0.0, "domain.dx = 0.0 is out of range"),
        ("domain", "size", [0.4, -0.4, 0.4], "domain.size = [0.4, -0.4, 0.4] is out of range"),
        ("time", "t_end", 0, "time.t_end = 0.0 is out of range"),
        ("time", "dt", -1e-3, "time.dt = -0.001 is out of range"),
        ("time", "max_steps", -5, "time.max_steps = -5 is out of range"),
    ],
)
def test_out_of_range(table, key, value, expected):
    data = minimal()
    data[table][key] = value
    assert error(data).startswith(expected)


@pytest.mark.parametrize(
    ("key", "value", "expected"),
    [
        ("every", 0.0, "output: every = 0.0, every_steps = 0 and every_wall = 0.0 are all off"),
        ("every", -1.0, "output.every = -1.0 is out of range"),
        ("every_steps", -2, "output.every_steps = -2 is out of range"),
        ("log_every", 0, "output.log_every = 0 is out of range"),
        ("file", "", "output.file = '' is out of range"),
        ("file", "../up.h5", "output.file = '../up.h5' is out of range: must be inside --out"),
        ("file", "/tmp/abs.h5", "output.file = '/tmp/abs.h5' is out of range: must be a file name relative"),
        ("file", "checkpoint.h5", "output.file = 'checkpoint.h5' is out of range: must be not a name sphve"),
        ("fields", ["position", "pressure"], "output.fields = ['position', 'pressure'] is out of range"),
        ("fields", "position", "output.fields = 'position' must be a list of strings"),
        ("precision", "float16", "output.precision = 'float16' is out of range"),
        ("bodies_every", -1, "output.bodies_every = -1 is out of range"),
        ("checkpoint_every", -1.0, "output.checkpoint_every = -1.0 is out of range"),
    ],
)
def test_output_out_of_range(key, value, expected):
    data = minimal()
    data["output"] = {key: value}
    assert error(data).startswith(expected)


def test_extra_writers():
    """[[writers]]: a float32 positions-only file every 5 steps beside the main file; checked like output."""
    data = minimal()
    data["writers"] = [{"file": "pos.h5", "every_steps": 5, "fields": ["position"], "precision": "float32"}]
    scene = load_scene(data)
    assert scene.writers[0].fields == ("position",) and scene.writers[0].every_steps == 5
    assert load_scene(scene_to_dict(scene)) == scene
    data["writers"] = [{"file": "pos.h5"}]
    assert error(data).startswith("writers[0]: every = 0.0, every_steps = 0 and every_wall = 0.0 are all off")
    data["writers"] = [{"file": "sphve.hdf5", "every": 0.1}]
    assert error(data).startswith("writers[0].file = 'sphve.hdf5' shares its name (without extension) with "
                                  "output.file")
    data["writers"] = [{"file": "b.h5", "every": 0.1, "colour": 1}]
    assert "writers[0].colour" in error(data)


def test_polymer_needs_relaxation_time():
    data = minimal()
    data["fluid"]["beta"] = 0.5
    message = error(data)
    assert message.startswith("fluid.relaxation_time = 0.0 is out of range: must be > 0 when fluid.beta > 0")


def test_size_not_multiple_of_dx_names_component_and_dx():
    data = minimal()
    data["domain"]["size"] = [0.4, 0.43, 0.4]
    message = error(data)
    assert message.startswith("domain.size = [0.4, 0.43, 0.4] is not a multiple of domain.dx")
    assert "0.43" in message and "0.05" in message and "y extent" in message


def test_size_multiple_of_dx_within_float_tolerance():
    data = minimal()
    data["domain"].update(size=[0.3, 0.7, 1.1], dx=0.1)  # 0.3 / 0.1 = 2.9999999999999996 in floating point
    assert load_scene(data).domain.cells == (3, 7, 11)


def test_size_smaller_than_dx_rejected():
    data = minimal()
    data["domain"]["size"] = [0.4, 0.01, 0.4]
    assert error(data).startswith("domain.size = [0.4, 0.01, 0.4] is not a multiple of domain.dx")


# --- walls ----------------------------------------------------------------------------------------------


def test_walls_defaults_and_auto_layers():
    scene = load_scene(with_walls())
    assert scene.walls == (Walls(normal="z", layers=5),)
    assert scene.periodic == (True, True, False)
    data = with_walls(normal="x", layers=0)
    data["domain"]["r_cut"] = 3.0
    scene = load_scene(data)
    assert scene.walls[0].layers == 4 and scene.walls[0].axis == 0 and scene.periodic == (False, True, True)


def test_walls_layers_below_r_cut_rejected():
    message = error(with_walls(layers=3))
    assert message.startswith("walls.layers = 3 is out of range: must be >= domain.r_cut = 4.0")


def test_walls_layers_equal_r_cut_accepted():
    assert load_scene(with_walls(layers=4)).walls[0].layers == 4


def test_wall_velocity_along_normal_rejected():
    message = error(with_walls(normal="y", velocity_high=[1.0, 0.5, 0.0]))
    assert message.startswith("walls.velocity_high = [1.0, 0.5, 0.0] has a component along the wall normal")
    assert "'y'" in message


def test_wall_normal_must_be_axis():
    assert error(with_walls(normal="w")).startswith("walls.normal = 'w' is out of range: must be one of 'x'")


def test_channel_narrower_than_two_cutoffs_rejected():
    data = with_walls(normal="z")
    data["domain"]["size"] = [0.4, 0.4, 0.35]
    message = error(data)
    assert message.startswith("domain.size = [0.4, 0.4, 0.35] is too small along the wall normal 'z'")
    assert "two cut-offs" in message


def test_channel_of_exactly_two_cutoffs_accepted():
    data = with_walls(normal="z")
    data["domain"]["size"] = [0.4, 0.4, 0.4]
    assert load_scene(data).domain.size[2] == 0.4


# --- files and sources ----------------------------------------------------------------------------------


def test_invalid_toml(tmp_path):
    path = tmp_path / "x.toml"
    path.write_text("[domain\nsize = 1\n")
    message = error(path)
    assert message.startswith(f"scene file {str(path)!r}: invalid TOML: ")


def test_unknown_source_lists_builtins():
    message = error("foo")
    assert message.startswith("no scene file or built-in scene named 'foo'; built-ins: ")
    assert "couette-startup" in message


def test_source_of_wrong_type():
    with pytest.raises(TypeError):
        load_scene(42)  # type: ignore[arg-type]


# --- overrides ------------------------------------------------------------------------------------------


def test_overrides_numbers_lists_and_bare_strings():
    scene = load_scene(
        "couette-startup",
        [
            "fluid.beta=0.5",
            "fluid.body_force=[1,0,0]",
            "walls.normal = y",
            "walls.velocity_low=[0, 0, -1]",
            "walls.velocity_high=[0,0,1]",
            "output.file=run1.h5",
            "time.force_dt=true",
            'name="renamed"',
        ],
    )
    assert scene.fluid.beta == 0.5 and scene.fluid.body_force == (1.0, 0.0, 0.0)
    assert scene.walls[0].normal == "y" and scene.walls[0].velocity_low == (0.0, 0.0, -1.0)
    assert scene.output.file == "run1.h5" and scene.time.force_dt is True and scene.name == "renamed"


def test_override_creates_table():
    scene = load_scene(minimal(), ["walls.normal=z"])
    assert scene.walls and scene.walls[0].normal == "z" and scene.periodic == (True, True, False)


def test_override_unknown_key_suggests():
    assert error(minimal(), ["fluid.bta=0.5"]) == "unknown key 'fluid.bta'; did you mean 'fluid.beta'?"
    assert error(minimal(), ["wals.normal=z"]) == "unknown key 'wals'; did you mean 'walls'?"


def test_override_values_are_type_checked():
    assert error(minimal(), ["fluid.rho=abc"]) == "fluid.rho = 'abc' has type str; expected a number"


@pytest.mark.parametrize("item", ["fluid.beta", "=3", "fluid..beta=1", ".beta=1"])
def test_override_syntax_errors(item):
    message = error(minimal(), [item])
    assert message.startswith(f"invalid override {item!r}")


def test_override_through_non_table():
    assert "'domain.dx' is not a table" in error(minimal(), ["domain.dx.x=1"])


# --- round trip and immutability ------------------------------------------------------------------------


def test_scene_to_dict_round_trip():
    data = with_walls(normal="x", velocity_high=[0.0, 2.0, 0.0])
    data["domain"].update(dims=[2, 0, 1], jitter=0.1, layout="slab")
    data["fluid"].update(beta=0.3, relaxation_time=0.2, body_force=[0.0, 0.0, -1.0])
    scene = load_scene(data)
    plain = scene_to_dict(scene)
    assert plain["domain"]["dims"] == [2, 0, 1] and plain["walls"]["layers"] == 5
    assert isinstance(plain["domain"]["size"], list)
    assert load_scene(plain) == scene
    assert "walls" not in scene_to_dict(load_scene(minimal()))


def test_dataclasses_are_frozen():
    scene = load_scene("couette-startup")
    with pytest.raises(dataclasses.FrozenInstanceError):
        scene.name = "other"  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        scene.fluid.beta = 0.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        scene.domain.dx = 1.0  # type: ignore[misc]


def test_direct_construction_is_validated():
    domain = Domain(size=[0.4, 0.4, 0.4], dx=0.05)
    assert domain.size == (0.4, 0.4, 0.4)
    with pytest.raises(SceneError, match=r"^fluid\.beta = 1\.0 is out of range"):
        Fluid(eta=1.0, c_s=1.0, rho0=0.9, beta=1.0)
    with pytest.raises(SceneError, match=r"^walls\.layers = 2 is out of range"):
        Scene(
            name="s",
            domain=domain,
            fluid=Fluid(eta=1.0, c_s=1.0, rho0=0.9),
            walls=Walls(layers=2),
            time=Time(t_end=1.0),
            output=Output(every=0.1),
        )


def test_ratio_cap_default_and_range():
    # the default model is uncapped (floor dx/2), model = "paper" takes Morris (1997)'s cap 0.5; a
    # non-positive cap is refused with the key named
    walls = load_scene(with_walls(normal="z")).walls[0]
    assert math.isinf(walls.ratio_cap) and walls.d_floor == 0.5
    assert load_scene({**with_walls(normal="z"), "model": "paper"}).walls[0].ratio_cap == 0.5
    msg = error(with_walls(normal="z", ratio_cap=0.0))
    assert "walls.ratio_cap = 0.0 is out of range" in msg


# --- rigid spheres --------------------------------------------------------------------------------------


def with_spheres(*spheres, **walls) -> dict:
    """A 4 x 4 x 4 periodic box at dx = 0.25 (so 2 dx = 0.5) holding ``spheres``; [walls] if ``walls``."""
    data = minimal()
    data["domain"].update(size=[4.0, 4.0, 4.0], dx=0.25)
    data["spheres"] = [dict(sphere) for sphere in spheres]
    if walls:
        data["walls"] = walls
    return data


def ball(x=2.0, y=2.0, z=2.0, radius=1.0, **keys) -> dict:
    """One raw [[spheres]] entry."""
    return {"centre": [x, y, z], "radius": radius, **keys}


SPHERES_EXAMPLE = """
[domain]
size = [4.0, 4.0, 4.0]
dx = 0.25
[fluid]
rho = 2.0
eta = 1.0
c_s = 10.0
[time]
t_end = 1.0

[[spheres]]
centre = [1.0, 1.0, 1.0]
radius = 0.75

[[spheres]]
centre = [3.0, 3.0, 3.0]
radius = 0.5
motion = "prescribed"
velocity = [0.5, 0, 0]
omega = [0, 0, 2]
density = 3.0
force = [0, 0, -1.5]
ratio_cap = 1.0
all_shells = true
"""


def test_spheres_defaults_and_round_trip(tmp_path):
    path = tmp_path / "spheres.toml"
    path.write_text(SPHERES_EXAMPLE)
    scene = load_scene(path)
    first, second = scene.spheres
    # density defaults to fluid.rho (neutrally buoyant); the rest to the schema defaults
    assert first == Sphere(centre=(1.0, 1.0, 1.0), radius=0.75, density=2.0)
    assert first.motion == "free" and first.velocity == first.omega == first.force == (0.0, 0.0, 0.0)
    assert math.isinf(first.ratio_cap) and first.d_floor == 0.5 and first.all_shells is False
    assert first.mass == pytest.approx(2.0 * 4.0 / 3.0 * math.pi * 0.75**3)
    assert second == Sphere(
        centre=(3.0, 3.0, 3.0),
        radius=0.5,
        motion="prescribed",
        velocity=(0.5, 0.0, 0.0),
        omega=(0.0, 0.0, 2.0),
        density=3.0,
        force=(0.0, 0.0, -1.5),
        ratio_cap=1.0,
        all_shells=True,
    )
    assert isinstance(scene.spheres, tuple) and isinstance(second.velocity[0], float)
    plain = scene_to_dict(scene)
    assert plain["spheres"][0]["density"] == 2.0 and plain["spheres"][1]["omega"] == [0.0, 0.0, 2.0]
    assert load_scene(plain) == scene
    assert "spheres" not in scene_to_dict(load_scene(minimal())) and load_scene(minimal()).spheres == ()


def test_empty_sphere_array_accepted():
    assert load_scene(with_spheres()).spheres == ()


@pytest.mark.parametrize(
    ("key", "value", "expected"),
    [
        ("radius", 0.0, "spheres[1].radius = 0.0 is out of range: must be > 0"),
        ("radius", 0.4, "spheres[1].radius = 0.4 is out of range: must be >= 2 domain.dx = 0.5"),
        ("motion", "floating", "spheres[1].motion = 'floating' is out of range: must be one of 'free'"),
        ("density", -1, "spheres[1].density = -1.0 is out of range: must be > 0"),
        ("ratio_cap", 0, "spheres[1].ratio_cap = 0.0 is out of range: must be > 0"),
        ("centre", [2, 4, 2], "spheres[1].centre = [2.0, 4.0, 2.0] is outside the fluid region: y = 4.0"),
        ("centre", [-0.5, 2, 2], "spheres[1].centre = [-0.5, 2.0, 2.0] is outside the fluid region: x"),
        ("centre", [1, 2], "spheres[1].centre = [1, 2] must be a list of 3 numbers"),
        ("omega", [0, "a", 0], "spheres[1].omega = [0, 'a', 0] must be a list of 3 numbers"),
        ("all_shells", 1, "spheres[1].all_shells = 1 has type int; expected a boolean"),
        ("radius", float("nan"), "spheres[1].radius = nan is not a finite number"),
    ],
)
def test_sphere_errors_name_the_sphere(key, value, expected):
    # the second sphere is the bad one, so the message must carry its index
    data = with_spheres(ball(x=1.0, radius=0.5), ball(x=3.0, radius=0.5))
    data["spheres"][1][key] = value
    assert error(data).startswith(expected)


def test_radius_under_two_dx_refused_and_two_dx_accepted():
    message = error(with_spheres(ball(radius=0.49)))
    assert message.startswith("spheres[0].radius = 0.49 is out of range: must be >= 2 domain.dx = 0.5")
    assert load_scene(with_spheres(ball(radius=0.5))).spheres[0].radius == 0.5


@pytest.mark.parametrize("key", ["velocity", "omega"])
def test_fixed_sphere_must_not_move(key):
    message = error(with_spheres(ball(motion="fixed", **{key: [0.0, 1.0, 0.0]})))
    assert message.startswith(f"spheres[0].{key} = [0.0, 1.0, 0.0] is out of range: must be [0.0, 0.0, 0.0]")
    assert "spheres[0].motion = 'fixed'" in message
    assert load_scene(with_spheres(ball(motion="prescribed", **{key: [0, 1, 0]}))).spheres[0].motion


def test_sphere_larger_than_periodic_box():
    message = error(with_spheres(ball(radius=2.0)))
    assert message.startswith("spheres[0].radius = 2.0 makes the sphere larger than the box")
    assert "4.0" in message
    data = with_spheres(ball(radius=1.5))
    data["domain"]["size"] = [4.0, 2.5, 4.0]
    assert "periodic y extent 2.5" in error(data)


@pytest.mark.parametrize(("z", "wall"), [(0.8, "z = 0.0"), (3.5, "z = 4.0"), (1.0, "z = 0.0")])
def test_sphere_overlapping_wall(z, wall):
    message = error(with_spheres(ball(z=z, radius=1.0), normal="z"))
    assert message.startswith(f"spheres[0].centre = [2.0, 2.0, {z!r}] with spheres[0].radius = 1.0 overlaps")
    assert f"the wall at {wall}" in message


def test_sphere_clear_of_walls_and_across_periodic_faces_accepted():
    # near the periodic x faces is fine (the sphere wraps); clear of the z walls by any gap
    scene = load_scene(with_spheres(ball(x=0.2, z=1.05), ball(x=2.5, z=2.95), normal="z"))
    assert len(scene.spheres) == 2 and scene.periodic == (True, True, False)


def test_overlapping_spheres():
    message = error(with_spheres(ball(x=1.0), ball(x=2.5, y=0.5), ball(x=2.2, y=2.5, radius=0.5)))
    assert message.startswith("spheres[0] and spheres[2] overlap: centre distance 1.3 (minimum image)")
    assert "radii sum 1.5" in message and "spheres[2].centre = [2.2, 2.5, 2.0]" in message


def test_overlap_across_periodic_boundary_uses_minimum_image():
    # plain distance 3 > 2, but the minimum image is 1 apart
    message = error(with_spheres(ball(x=0.5), ball(x=3.5)))
    assert message.startswith("spheres[0] and spheres[1] overlap: centre distance 1 (minimum image)")
    assert "radii sum 2" in message


def test_touching_spheres_refused():
    assert "overlap: centre distance 2 " in error(with_spheres(ball(x=1.0), ball(x=3.0)))


def test_sphere_unknown_and_missing_keys():
    data = with_spheres(ball())
    data["spheres"][0]["raduis"] = data["spheres"][0].pop("radius")
    assert error(data) == "unknown key 'spheres[0].raduis'; did you mean 'spheres[0].radius'?"
    data = with_spheres(ball())
    del data["spheres"][0]["centre"]
    assert error(data) == "missing required key 'spheres[0].centre'"
    data = minimal()
    data["sphere"] = [ball()]
    assert error(data) == "unknown key 'sphere'; did you mean 'spheres'?"


def test_spheres_as_table_refused(tmp_path):
    path = tmp_path / "table.toml"
    path.write_text(SPHERES_EXAMPLE.replace("[[spheres]]", "[spheres]", 1).split("[[spheres]]")[0])
    message = error(path)
    assert message.startswith("spheres = {'centre': [1.0, 1.0, 1.0], 'radius': 0.75} has type table")
    assert message.endswith("expected an array of tables ([[spheres]] entries)")
    data = with_spheres(ball())
    data["spheres"].append(3)
    assert error(data) == "spheres[1] = 3 has type int; expected a table"


def test_sphere_overrides():
    data = with_spheres(ball(x=1.0, radius=0.5), ball(x=3.0, radius=0.5))
    scene = load_scene(data, ["spheres.0.radius=0.75", "spheres.1.motion=fixed", "spheres.1.centre=[3,3,3]"])
    assert scene.spheres[0].radius == 0.75 and scene.spheres[1].motion == "fixed"
    assert scene.spheres[1].centre == (3.0, 3.0, 3.0)
    assert data == with_spheres(ball(x=1.0, radius=0.5), ball(x=3.0, radius=0.5))
    # override values are checked like file values, under the sphere's key
    assert error(data, ["spheres.1.radius=2"]).startswith("spheres[1].radius = 2.0 makes the sphere larger")


@pytest.mark.parametrize(
    ("item", "expected"),
    [
        ("spheres.2.radius=1", "index 2 is out of range: 'spheres' has 2 entries"),
        ("spheres.radius=1", "'spheres' is not a table (index its entries: spheres.0.radius)"),
        ("fluid.0=1", "'fluid' is not a list"),
        ("spheres.0.radius.1=1", "'spheres.0.radius' is not a list"),
    ],
)
def test_sphere_override_errors(item, expected):
    data = with_spheres(ball(x=1.0, radius=0.5), ball(x=3.0, radius=0.5))
    assert error(data, [item]) == f"invalid override {item!r}: {expected}"


def test_index_override_without_spheres_creates_nothing():
    data = minimal()
    with pytest.raises(SceneError, match=r"'spheres' is not a list$"):
        apply_overrides(data, ["spheres.0.radius=1"])
    assert data == minimal()


def test_direct_sphere_construction_is_validated():
    sphere = Sphere(centre=[1, 2, 3], radius=1, density=1.0)
    assert sphere.centre == (1.0, 2.0, 3.0)
    assert hash(sphere) == hash(Sphere(centre=(1, 2, 3), radius=1, density=1))
    parts = dict(
        name="s",
        domain=Domain(size=[4.0, 4.0, 4.0], dx=0.25),
        fluid=Fluid(eta=1.0, c_s=1.0, rho0=0.9),
        time=Time(t_end=1.0),
        output=Output(every=0.1),
    )
    scene = Scene(spheres=[sphere], **parts)
    assert scene.spheres == (sphere,)
    with pytest.raises(SceneError, match=r"^spheres\[1\]\.radius = -1 is out of range: must be > 0"):
        Scene(spheres=[sphere, Sphere(centre=(3, 3, 1), radius=-1, density=1.0)], **parts)
    with pytest.raises(SceneError, match=r"^spheres\[\]\.force = \[1, 2\] must be a list of 3 numbers"):
        Sphere(centre=(1, 2, 3), radius=1, density=1.0, force=[1, 2])
    with pytest.raises(TypeError):
        Scene(spheres=[{"centre": (1, 2, 3), "radius": 1}], **parts)  # type: ignore[list-item]


# --- model presets, viscous form and the no-slip floor ------------------------------------------------


def test_model_preset_supplies_defaults_and_explicit_keys_win():
    data = with_walls(normal="z")
    data["spheres"] = [{"centre": [0.2, 0.2, 0.2], "radius": 0.1}]
    default = load_scene(data)
    assert default.model == "sphve" and default.fluid.viscous_form == "hu-adams"
    assert default.fluid.boundary_viscous_form == "morris" and default.fluid.boundary_gradient == "full"
    assert math.isinf(default.walls[0].ratio_cap) and math.isinf(default.spheres[0].ratio_cap)
    assert default.walls[0].d_floor == default.spheres[0].d_floor == 0.5
    paper = load_scene(data, ["model=paper"])
    assert paper.model == "paper"
    assert paper.fluid.viscous_form == paper.fluid.boundary_viscous_form == "hu-adams"
    assert paper.walls[0].ratio_cap == 0.5 and paper.spheres[0].ratio_cap == 0.5
    morris = load_scene(data, ["model=morris"])
    assert morris.fluid.viscous_form == morris.fluid.boundary_viscous_form == "morris"
    assert math.isinf(morris.walls[0].ratio_cap) and math.isinf(morris.spheres[0].ratio_cap)
    assert morris.walls[0].d_floor == morris.spheres[0].d_floor == 0.25 and paper.walls[0].d_floor == 0.0
    assert default.spheres[0].shells == "fibonacci"
    assert paper.spheres[0].shells == morris.spheres[0].shells == "rings"
    assert load_scene(data, ["model=paper", "spheres.0.shells=fibonacci"]).spheres[0].shells == "fibonacci"
    mixed = load_scene(data, ["model=morris", "walls.ratio_cap=0.5", "fluid.viscous_form=hu-adams"])
    assert mixed.walls[0].ratio_cap == 0.5 and mixed.fluid.viscous_form == "hu-adams"
    assert math.isinf(mixed.spheres[0].ratio_cap)
    assert load_scene(scene_to_dict(morris)) == morris
    assert load_scene(scene_to_dict(default)) == default and load_scene(scene_to_dict(paper)) == paper
    # the dataclass defaults are the default model's, so a scene built in code gets the same discretisation
    assert (Walls(layers=5),) == default.walls


@pytest.mark.parametrize(
    ("overrides", "expected"),
    [
        (["model=morrs"], "model = 'morrs' is out of range: must be one of 'sphve', 'paper', 'morris'"),
        (["fluid.viscous_form=espanol"],
         "fluid.viscous_form = 'espanol' is out of range: must be one of 'hu-adams', 'morris'"),
        (["fluid.boundary_viscous_form=full"],
         "fluid.boundary_viscous_form = 'full' is out of range: must be one of 'hu-adams', 'morris'"),
        (["fluid.boundary_gradient=half"],
         "fluid.boundary_gradient = 'half' is out of range: must be one of 'full', 'rotation-free'"),
        (["walls.d_floor=-0.1"], "walls.d_floor = -0.1 is out of range: must be in [0, 1] (fraction of dx)"),
        (["spheres.0.d_floor=2"],
         "spheres[0].d_floor = 2.0 is out of range: must be in [0, 1] (fraction of dx)"),
        (["spheres.0.shells=cubic"],
         "spheres[0].shells = 'cubic' is out of range: must be one of 'rings', 'fibonacci'"),
    ],
)
def test_model_viscous_form_and_floor_errors(overrides, expected):
    data = with_walls(normal="z")
    data["spheres"] = [{"centre": [0.2, 0.2, 0.2], "radius": 0.1}]
    assert expected in error(data, overrides)


def test_only_ratio_cap_accepts_infinity():
    assert math.isinf(load_scene(with_walls(normal="z"), ["walls.ratio_cap=inf"]).walls[0].ratio_cap)
    walls = with_walls(normal="z")
    assert "walls.d_floor = inf is not a finite number" in error(walls, ["walls.d_floor=inf"])
    assert "walls.ratio_cap = nan is not a finite number" in error(walls, ["walls.ratio_cap=nan"])


# --- wall pairs on several axes, lubrication and repulsion (issue 13) ---------------------------------------


def closed_box() -> dict:
    data = minimal()
    data["domain"]["size"] = [0.5, 0.4, 0.45]
    data["walls"] = [{"normal": "z", "velocity_high": [1.0, 0, 0]}, {"normal": "x"}, {"normal": "y"}]
    return data


def test_closed_box_has_three_wall_pairs_and_no_periodic_axis():
    scene = load_scene(closed_box())
    assert [w.normal for w in scene.walls] == ["z", "x", "y"] and scene.periodic == (False, False, False)
    assert all(w.layers == 5 and math.isinf(w.ratio_cap) for w in scene.walls)
    assert load_scene(scene_to_dict(scene)) == scene
    single = load_scene(with_walls(normal="x"))
    assert scene_to_dict(single)["walls"]["normal"] == "x"  # one pair stays a [walls] table
    assert load_scene({**minimal(), "walls": [{"normal": "x"}]}) == single  # [[walls]] with one entry


@pytest.mark.parametrize(
    ("walls", "expected"),
    [
        ([{"normal": "z"}, {"normal": "z"}],
         "walls[1].normal = 'z' repeats walls[0].normal: one wall pair per axis"),
        ([{"normal": "z"}, {"normal": "q"}],
         "walls[1].normal = 'q' is out of range: must be one of 'x', 'y', 'z'"),
        ([{"normal": "z"}, {"normal": "x", "velocity_low": [1, 0, 0]}],
         "walls[1].velocity_low = [1.0, 0.0, 0.0] has a component along the wall normal 'x'"),
        ([{"normal": "z"}, {"normal": "x", "ratio_cap": 0}], "walls[1].ratio_cap = 0.0 is out of range"),
        ("z", "walls = 'z' has type str; expected a table ([walls]) or an array of tables ([[walls]] "
              "entries)"),
    ],
)
def test_wall_array_errors_name_the_entry(walls, expected):
    data = minimal()
    data["walls"] = walls
    assert expected in error(data)


def test_sphere_must_clear_every_wall_pair():
    data = closed_box()
    data["spheres"] = [{"centre": [0.05, 0.2, 0.2], "radius": 0.1}]
    assert "overlaps the wall at x = 0.0 (walls[1].normal = 'x')" in error(data)


def test_lubrication_and_repulsion_defaults_and_errors():
    scene = load_scene(minimal())
    lub, rep = scene.lubrication, scene.repulsion
    assert lub.enabled and lub.cutoff == 2.0 and lub.cutoff_unit == "dx" and lub.tangential_fraction == 0.25
    assert lub.s_min == 1e-5 and lub.viscosity == "total" and not lub.walls
    assert rep.force == 0.0 and rep.walls
    cases = [("lubrication.cutoff=0", "lubrication.cutoff = 0.0 is out of range: must be > 0"),
             ("lubrication.viscosity='polymer'", "lubrication.viscosity = 'polymer' is out of range"),
             ("lubrication.cutoff_unit='a'", "lubrication.cutoff_unit = 'a' is out of range"),
             ("lubrication.cutof=1", "unknown key 'lubrication.cutof'; did you mean 'lubrication.cutoff'?"),
             ("repulsion.force=-1", "repulsion.force = -1.0 is out of range: must be >= 0"),
             ("repulsion.tau=0", "repulsion.tau = 0.0 is out of range: must be > 0 (1/length)")]
    for override, expected in cases:
        assert expected in error(minimal(), [override]), override


def test_the_key_table_of_docs_scenes_is_the_schemas():
    """docs/scenes.md's key table is the one `sphve.scene.keytable` writes from the fields' ``doc`` metadata
    (`python -m sphve.scene.keytable --write` after a change), and every key of every table has a row
    (only the scene's nested tables, documented by their own keys, have none)."""
    import dataclasses

    from sphve.scene import keytable

    text = keytable.PAGE.read_text()
    a, b = keytable.page_table(text)
    assert text[a:b] == keytable.table()
    tables = {p.split("[")[0].rstrip(".") for p, _ in keytable.TABLES if p}
    for prefix, cls in keytable.TABLES:
        shared = {s for f in dataclasses.fields(cls) for s in f.metadata.get("also", ())}
        for f in dataclasses.fields(cls):
            nested = prefix == "" and f.name in tables
            assert "doc" in f.metadata or f.name in shared or nested, (prefix, f.name)
