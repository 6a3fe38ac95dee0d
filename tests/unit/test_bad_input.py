"""A corpus of malformed scenes and command lines: each ends `sphve run` with one line naming the key or the
path, a non-zero exit (2), no traceback, and no output file (nothing is written before the checks pass).
A scene too large for the machine is refused before allocating, with its estimated size."""

import os

import pytest

from sphve.cli import main

#: A valid scene (a small Newtonian channel with one sphere) that the TOML cases break one way each.
GOOD = """
[domain]
size = [2.0, 2.0, 2.0]
dx = 0.25
[fluid]
eta = 1.0
c_s = 10.0
[walls]
normal = "z"
velocity_high = [1.0, 0.0, 0.0]
[[spheres]]
centre = [1.0, 1.0, 1.0]
radius = 0.5
[time]
t_end = 0.01
"""

# (case id, --set overrides on the built-in couette-startup, expected fragment of the one line)
SETS = [
    ("unknown key", ["fluid.bta=0.5"], "fluid.bta"),
    ("unknown table", ["fluidd.eta=1"], "fluidd"),
    ("wrong type", ["fluid.eta='thick'"], "fluid.eta"),
    ("nan", ["fluid.eta=nan"], "fluid.eta"),
    ("inf", ["fluid.eta=inf"], "fluid.eta"),
    ("zero dx", ["domain.dx=0"], "domain.dx"),
    ("negative dx", ["domain.dx=-0.1"], "domain.dx"),
    ("zero size", ["domain.size=[0.0, 0.4, 1.0]"], "domain.size"),
    ("short vector", ["domain.size=[0.4, 1.0]"], "domain.size"),
    ("nan in a vector", ["domain.size=[0.4, nan, 1.0]"], "domain.size"),
    ("zero t_end", ["time.t_end=0"], "time.t_end"),
    ("negative t_end", ["time.t_end=-1"], "time.t_end"),
    ("nan dt", ["time.dt=nan"], "time.dt"),
    ("dt above the limit", ["time.dt=1.0"], "time.dt"),
    ("zero sound speed", ["fluid.c_s=0"], "fluid.c_s"),
    ("beta above 1", ["fluid.beta=1.5"], "fluid.beta"),
    ("negative density", ["fluid.rho=-1"], "fluid.rho"),
    ("bad wall normal", ["walls.normal='w'"], "walls.normal"),
    ("unknown model", ["model='fast'"], "model"),
    ("nan output cadence", ["output.every=nan"], "output.every"),
    ("output outside --out", ["output.file='../x.h5'"], "output.file"),
    ("absolute output", ["output.file='/tmp/x.h5'"], "output.file"),
    ("unknown output field", ["output.fields=['pressure']"], "output.fields"),
    ("zero guard bound", ["guards.mach=0"], "guards.mach"),
    ("negative repulsion", ["repulsion.force=-1"], "repulsion.force"),
    ("zero lubrication cut-off", ["lubrication.cutoff=0"], "lubrication.cutoff"),
    ("override without a value", ["fluid.eta"], "fluid.eta"),
    ("too many particles", ["domain.dx=0.0005"], "particles"),
    ("seed beyond 64 bits", ["domain.seed=123456789012345678901234567890"], "domain.seed"),
    ("negative seed beyond 64 bits", ["domain.seed=-9223372036854775809"], "domain.seed"),
    ("forced dt longer than t_end", ["time.t_end=1e-4", "time.dt=1e-3"], "time.dt"),
    ("an override nested too deeply", ["fluid.eta=" + "[" * 2000 + "]" * 2000], "nested too deeply"),
]

# (case id, the scene file text, expected fragment)
FILES = [
    ("toml syntax error", GOOD.replace("eta = 1.0", "eta = = 1.0"), "scene.toml"),
    ("binary junk", None, "scene.toml"),
    ("empty file", "", "[domain]"),
    ("missing table", GOOD.replace("[fluid]\neta = 1.0\nc_s = 10.0\n", ""), "[fluid]"),
    ("spheres overlap", GOOD + "[[spheres]]\ncentre = [1.5, 1.0, 1.0]\nradius = 0.5\n", "overlap"),
    ("sphere in a wall", GOOD.replace("centre = [1.0, 1.0, 1.0]", "centre = [1.0, 1.0, 0.3]"),
     "overlaps the wall"),
    ("sphere outside the box", GOOD.replace("centre = [1.0, 1.0, 1.0]", "centre = [1.0, 3.0, 1.0]"),
     "outside the fluid region"),
    ("zero radius", GOOD.replace("radius = 0.5", "radius = 0.0"), "spheres[0].radius"),
    ("spheres not an array", GOOD.replace("[[spheres]]", "[spheres]"), "spheres"),
    ("arrays nested too deeply", GOOD + "deep = " + "[" * 2000 + "]" * 2000 + "\n", "nested too deeply"),
]

# (case id, argv after `run`, expected fragment) with OUT replaced by a fresh folder
ARGV = [
    ("no scene", ["--out", "OUT"], "give a scene"),
    ("missing scene file", ["no-such-scene.toml", "--out", "OUT"], "no-such-scene"),
    ("zero max steps", ["couette-startup", "--out", "OUT", "--max-steps", "0"], "--max-steps"),
    ("bad max memory", ["couette-startup", "--out", "OUT", "--max-memory", "lots"], "--max-memory"),
    ("max memory exceeded", ["couette-startup", "--out", "OUT", "--max-memory", "1M"], "--max-memory"),
    ("nan t-end", ["couette-startup", "--out", "OUT", "--t-end", "nan"], "time.t_end"),
    ("negative checkpoint wall", ["couette-startup", "--out", "OUT", "--checkpoint-wall", "-5"],
     "--checkpoint-wall"),
    ("restart without checkpoint", ["--restart", "OUT/none.h5", "--out", "OUT"], "no such file"),
]


def _expect_one_line(capsys, argv, needle, out_dir):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2, exc.value.code
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Traceback" not in err[0], err
    assert err[0].startswith("sphve: error: ") and needle in err[0], err[0]
    written = [f for f in os.listdir(out_dir)] if os.path.isdir(out_dir) else []
    assert not [f for f in written if f.endswith((".h5", ".xmf", ".frames"))], written


@pytest.mark.parametrize("overrides,needle", [c[1:] for c in SETS], ids=[c[0] for c in SETS])
def test_bad_scene_keys(tmp_path, capsys, overrides, needle):
    argv = ["run", "couette-startup", "--out", str(tmp_path / "out")]
    for o in overrides:
        argv += ["--set", o]
    _expect_one_line(capsys, argv, needle, tmp_path / "out")


@pytest.mark.parametrize("text,needle", [c[1:] for c in FILES], ids=[c[0] for c in FILES])
def test_bad_scene_files(tmp_path, capsys, text, needle):
    scene = tmp_path / "scene.toml"
    if text is None:
        scene.write_bytes(bytes(range(256)) * 8)
    else:
        scene.write_text(text)
    _expect_one_line(capsys, ["run", str(scene), "--out", str(tmp_path / "out")], needle, tmp_path / "out")


@pytest.mark.parametrize("argv,needle", [c[1:] for c in ARGV], ids=[c[0] for c in ARGV])
def test_bad_command_lines(tmp_path, capsys, argv, needle):
    out = str(tmp_path / "out")
    argv = ["run"] + [a.replace("OUT", out) for a in argv]
    _expect_one_line(capsys, argv, needle.replace("OUT", out), out)


def test_the_good_scene_runs(tmp_path):
    """The corpus's base scene is valid: each case above fails for the one thing it changes."""
    scene = tmp_path / "scene.toml"
    scene.write_text(GOOD)
    assert main(["run", str(scene), "--out", str(tmp_path / "out"), "--max-steps", "2"]) == 0

