"""Run the analytic validation cases: `sphve validate`."""

from ..run import logs
from ._common import fail, print_table

NAME = "validate"
HELP = "run analytic validation cases"


def add_arguments(p):
    """The options of `sphve validate`."""
    p.add_argument("cases", nargs="*", help="case names (default: all)")
    p.add_argument("--quick", action="store_true", help="short, coarse forms (as in the test suite)")
    p.add_argument("--json", action="store_true", help="one JSON object per case and line")
    p.add_argument("--table", metavar="FILE",
                   help="print the Markdown table of the JSON lines in FILE (from --json); run nothing")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a scene key in every case (sensitivity studies), e.g. walls.ratio_cap=1e9")


def run(args, comm):
    """Run validation cases; exit 0 iff all passed."""
    if args.table:
        from ..analysis.tables import validation_table

        return print_table(comm, args.table, validation_table)
    from ..validation.cases import CASES, run_case

    names = args.cases or list(CASES)
    unknown = [n for n in names if n not in CASES]
    if unknown:
        fail(comm, f"unknown validation case {unknown[0]!r}; cases: {', '.join(CASES)}")
    ok = True
    for name in names:
        res = run_case(name, comm, quick=args.quick, overrides=args.set or ())
        verdict = verdict_of(res)
        ok &= verdict != "FAIL"
        if args.json:
            logs.get().info(logs.json_line(res))
            continue
        cost = (f"  [{res['n_particles']} particles, {res['ranks']} ranks, {res['steps']} steps, "
                f"{res['wall_s']:.1f} s]" + (f" with {' '.join(args.set)}" if args.set else ""))
        if verdict == "smoke":
            why = res.get("smoke_reason", "SPHVE_SMOKE: cut short, nothing measured")
            logs.get().info(f"{res['case']}: smoke run ({why}){cost}")
            continue
        tol = "report only" if res["tolerance"] is None else f"tolerance {res['tolerance']:.1%}"
        logs.get().info(f"{res['case']}: {res['quantity']} error {res['error']:.3%} ({tol}) -> "
                        f"{verdict.upper() if verdict == 'pass' else verdict}{cost}")
    return 0 if ok else 1


def verdict_of(res):
    """A validation result's verdict: "pass", "FAIL", "report" (no tolerance) or "smoke" (no verdict)."""
    if res.get("result"):
        return res["result"]
    if res["tolerance"] is None:
        return "report"
    return "pass" if res["passed"] else "FAIL"
