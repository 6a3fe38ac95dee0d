"""Command line: `sphve run | scenes | warm | info | validate | bench | study | rheology | plan | stability |
post | profile`; runs unchanged under `mpiexec -n N`. Each command is a module of `sphve.commands` (its
options and its run function); this module builds the parser from them and ends every rank alike on an
error."""

import sys

from .commands import COMMANDS
from .commands._common import Parser, abort_job, closed_stdout, comm_world, fail
from .commands._common import without_launch_options as _without_launch_options  # noqa: F401 (tests)
from .commands.validate import verdict_of  # noqa: F401 (the validation report's callers)
from .run import logs


def build_parser():
    """The argparse tree of all sub-commands."""
    ap = Parser(prog="sphve", description=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)
    for cmd in COMMANDS:
        p = sub.add_parser(cmd.NAME, help=cmd.HELP)
        cmd.add_arguments(p)
        p.set_defaults(func=cmd.run)
    return ap


def main(argv=None):
    """Entry point of the `sphve` script: user errors end every rank with one line and exit 2, a closed stdout
    quietly with 141; any other exception on one rank prints its traceback and aborts the whole job."""
    args = build_parser().parse_args(argv)
    comm = comm_world()
    logs.configure(comm)
    from decomposition import DecompositionError

    from .core.timestep import TimeStepError
    from .io.checkpoint import CheckpointError
    from .io.paths import OutputPathError
    from .run.guards import GuardViolation
    from .run.resources import ResourceError
    from .scene import SceneError

    try:
        code = args.func(args, comm)
        sys.stdout.flush()  # a closed pipe shows here, not in the interpreter's flush at exit
        return code
    except (SceneError, TimeStepError, DecompositionError, OutputPathError, CheckpointError,
            ResourceError) as exc:
        fail(comm, str(exc))
    except GuardViolation as exc:  # the run went wrong: every rank stopped together (exit 3)
        files = getattr(exc, "files", None)
        where = f"; last frame in {files[0]}, its state in {files[1]}" if files else ""
        logs.configure(comm).error(f"sphve: stopped: {exc}{where}")
        sys.exit(3)
    except BrokenPipeError:  # stdout closed early (`sphve scenes | head -1`): no traceback
        return closed_stdout(comm)
    except SystemExit:
        raise
    except BaseException as exc:  # a bug, a crash, a KeyboardInterrupt: end the job on every rank
        abort_job(comm, exc)


if __name__ == "__main__":
    sys.exit(main())
