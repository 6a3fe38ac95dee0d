"""One Lees-Edwards pair trajectory (issue 29, `sphve.validation.shortrange_cases.pair_le_run`) as a JSON
row: its fore-aft asymmetry, closest gap and path. Usage (2 ranks):

    mpiexec -n 2 python scripts/studies/pair_le.py --res 3 --offset 0.8 \\
        [--set lubrication.torques=true] >> rows.jsonl
"""

import argparse
import json


def main():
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
