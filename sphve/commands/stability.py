"""The stability matrix: `sphve stability`."""

from ..run import logs
from ._common import print_table

NAME = "stability"
HELP = "short runs on stiff and extreme parameters: stable or why not"


def add_arguments(p):
    """The options of `sphve stability`."""
    p.add_argument("--quick", action="store_true", help="the subset the test suite runs (under a minute)")
    p.add_argument("--json", action="store_true", help="one JSON object per cell and line")
    p.add_argument("--table", metavar="FILE",
                   help="print the Markdown table of the JSON lines in FILE (from --json); run nothing")


def run(args, comm):
    """The stability matrix: each cell stable, or stopped / refused with the exact reason."""
    if args.table:
        from ..analysis.tables import stability_table

        return print_table(comm, args.table, stability_table)
    from ..validation.stability import run_matrix

    def report(row):
        if args.json:
            logs.get().info(logs.json_line(row))
        else:
            what = row["outcome"] + (f": {row['reason']}" if row["reason"] else "")
            logs.get().info(f"{row['group']:17s} {row['cell']:38s} {row['steps']:4d} steps  {what}")

    run_matrix(comm, quick=args.quick, report=report)
    return 0
