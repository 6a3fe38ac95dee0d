"""Which limit of the automatic dt binds in each shipped scene, at its model's factors and at Morris's (1):
the Markdown table of docs/accuracy.md ("The time step").

    .venv/bin/python scripts/pages/dt_limits.py

For each scene: its model, its model's factors on the sound and viscous limits, dt and the limit that
sets it (the plan's: `timestep.scene_timestep`, before a run's initial-acceleration check), the steps to
t_end, and the same at factor 1; the ratio of the step counts is what the factors save.
"""

from importlib import resources

from sphve.core.timestep import factor_overrides, scene_timestep
from sphve.scene import load_scene


def main():
    names = sorted(p.name[:-5] for p in resources.files("sphve.scenes").iterdir() if p.name.endswith(".toml"))
    print("| scene | model | sound, viscous factor | dt | binding limit | steps | steps at factor 1 | "
          "binding at 1 | fewer steps |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name in names:
        scene = load_scene(name)
        ts = scene_timestep(scene)
        base = scene_timestep(load_scene(name, factor_overrides(1)))
        f = f"{scene.time.sound_factor:g}, {scene.time.viscous_factor:g}"
        print(f"| {name} | {scene.model} | {f} | {ts.dt:.3e} | {ts.binding} | {ts.steps:,} | "
              f"{base.steps:,} | {base.binding} | x{base.steps / ts.steps:.2f} |")


if __name__ == "__main__":
    main()
