"""A channel profile against the analytic solution: `sphve profile`."""

from ..run import logs

NAME = "profile"
HELP = "plot u_x(z) of a channel run against the analytic solution"


def add_arguments(p):
    """The options of `sphve profile`."""
    p.add_argument("file", help="H5MD file written by `sphve run`")
    p.add_argument("--png", default="profile.png", help="output image (default: profile.png)")


def run(args, comm):
    """Plot the channel velocity profile of an output file against the analytic solution."""
    from ..analysis.post import profile_plot

    if comm.Get_rank() == 0:  # a serial post-processing step: rank 0 reads and plots
        worst = profile_plot(args.file, args.png)
        logs.get().info(f"wrote {args.png}; max |u - u_exact| over the plotted snapshots = {worst:.4g}")
    return 0
