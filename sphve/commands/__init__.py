"""One module per `sphve` command, each with its NAME, HELP, ``add_arguments(parser)`` and ``run(args, comm)``
(the exit code); `sphve.cli` builds the parser from them in this order."""

from . import bench, info, plan, post, profile, rheology, run, scenes, stability, study, validate, warm

COMMANDS = (run, scenes, warm, info, validate, bench, study, rheology, plan, stability, post, profile)
