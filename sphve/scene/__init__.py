"""Scene configuration: the validated, frozen description of one run, read from TOML or built in.

Everything the solver needs to set up a run comes from a :class:`Scene`; see ``load_scene``.
"""

from .load import apply_overrides, builtin_scenes, load_scene, scene_data, scene_to_dict
from .schema import (
    MOTIONS,
    Domain,
    Fluid,
    Lubrication,
    Output,
    Repulsion,
    Scene,
    SceneError,
    Sphere,
    Time,
    Walls,
    auto_wall_layers,
)

__all__ = [
    "MOTIONS",
    "Domain",
    "Fluid",
    "Lubrication",
    "Output",
    "Repulsion",
    "Scene",
    "SceneError",
    "Sphere",
    "Time",
    "Walls",
    "apply_overrides",
    "auto_wall_layers",
    "builtin_scenes",
    "load_scene",
    "scene_data",
    "scene_to_dict",
]
