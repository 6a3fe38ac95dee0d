"""List the built-in scenes: `sphve scenes`."""

from ..run import logs

NAME = "scenes"
HELP = "list built-in scenes"


def add_arguments(p):
    """The options of `sphve scenes`."""


def run(args, comm):
    """List the built-in scenes, one line each."""
    from ..scene import builtin_scenes

    scenes = builtin_scenes()
    width = max(len(n) for n in scenes)
    for name, desc in sorted(scenes.items()):
        logs.get().info(f"{name:<{width}}  {desc}")
    return 0
