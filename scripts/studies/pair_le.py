"""One Lees-Edwards pair trajectory (issue 29, `sphve.validation.shortrange_cases.pair_le_run`) as a JSON
row: its fore-aft asymmetry, closest gap and path. Usage (2 ranks):

    mpiexec -n 2 python scripts/studies/pair_le.py --res 3 --offset 0.8 \\
        [--reverse] [--re 0.025] [--set lubrication.torques=true] >> rows.jsonl

The reversal rows' return, Z back minus Z in at equal X (`return_offsets`), as a Markdown table:

    python scripts/studies/pair_le.py --returns docs/data/pair-le.jsonl

Each row's way in against Batchelor & Green's far-field trajectory from the same start (report only,
`sphve.validation.pair_trajectory`; |X| >= 3 a, where the far-field series holds):

    python scripts/studies/pair_le.py --way-in docs/data/pair-le.jsonl
"""

import argparse
import json


def returns_table(path):
    """The Markdown table of every reversal row in ``path``: Z_back - Z_in at the `RETURN_XS`."""
    from sphve.validation.shortrange_cases import RETURN_XS, return_offsets

    head = " | ".join(f"{x:g}" for x in RETURN_XS)
    lines = [f"| a/dx | Re | offset / a | torques | {head} | Z_end - Z_0 | steps |",
             "|" + "---|" * (len(RETURN_XS) + 6)]
    with open(path) as f:
        for line in f:
            r = json.loads(line)
            if not r.get("t_reversed"):
                continue
            o = return_offsets(r["path"], r["t_reversed"], r["box"][0])
            cells = " | ".join(f"{o[x]:+.3f}" if x in o else "-" for x in RETURN_XS)
            torques = "on" if r["torques"] else "off"
            lines.append(f"| {r['res']} | {r['Re']:g} | {r['offset']:g} | {torques} | {cells} | "
                         f"{r['Z_end'] - r['offset_initial']:+.3f} | {r['steps']:,} |")
    return "\n".join(lines)


WAY_IN_XS = (9.5, 8.0, 6.0, 4.0, 3.0)


def way_in_table(path):
    """The Markdown table of every row's Z on the way in at `WAY_IN_XS`, with Batchelor & Green's far-field
    trajectory from the first row's start as the first line."""
    import numpy as np

    from sphve.validation.pair_trajectory import trajectory, z_at

    with open(path) as f:
        rows = [json.loads(line) for line in f]
    head = " | ".join(f"{x:g}" for x in WAY_IN_XS)
    lines = [f"| run | {head} |", "|" + "---|" * (len(WAY_IN_XS) + 1)]
    p0 = rows[0]["path"][0]
    bg = trajectory((p0[1], 0.0, rows[0]["offset_initial"]), min(WAY_IN_XS) - 0.1, dt=2e-3)
    cells = " | ".join(f"{z_at(bg, x):+.3f}" for x in WAY_IN_XS)
    lines.append(f"| Batchelor & Green, far field | {cells} |")
    for r in rows:
        p = np.asarray(r["path"])
        if r.get("t_reversed"):
            p = p[p[:, 0] <= r["t_reversed"]]
        else:
            p = p[: int(np.argmin(np.abs(p[:, 1]))) + 1]
        torques = "on" if r["torques"] else "off"
        rev = ", reversed" if r.get("t_reversed") else ""
        name = f"a/dx {r['res']}, Re {r['Re']:g}, torques {torques}{rev}"
        lines.append(f"| {name} | " + " | ".join(f"{z_at(p, x):+.3f}" for x in WAY_IN_XS) + " |")
    return "\n".join(lines)


def main():
    import sys

    if len(sys.argv) == 3 and sys.argv[1] in ("--returns", "--way-in"):
        print((returns_table if sys.argv[1] == "--returns" else way_in_table)(sys.argv[2]))
        return
    from mpi4py import MPI

    from sphve.validation.shortrange_cases import PAIR_LE, pair_le_run

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--res", type=int, default=PAIR_LE["res"], help="a/dx")
    ap.add_argument("--offset", type=float, default=0.8, help="gradient offset / a")
    ap.add_argument("--re", type=float, default=PAIR_LE["re"], help="Reynolds number gamma a^2/nu")
    ap.add_argument("--strain", type=float, default=PAIR_LE["strain"], help="strain cap")
    ap.add_argument("--set", action="append", default=[], help="scene override key=value (repeatable)")
    ap.add_argument("--reverse", action="store_true", help="reverse the shear when the pair is aligned in "
                    "the gradient direction and run as long again (the reversal test)")
    args = ap.parse_args()
    row, _ = pair_le_run(MPI.COMM_WORLD, args.res, args.offset, args.strain, tuple(args.set),
                         reverse=args.reverse, re=args.re)
    if MPI.COMM_WORLD.rank == 0:
        print(json.dumps({**row, "set": args.set}), flush=True)


if __name__ == "__main__":
    main()
