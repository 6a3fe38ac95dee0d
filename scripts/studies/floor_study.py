"""The size of the floor on d_A in the default model's uncapped artificial velocity, measured (issue 11).

For each floor (in units of dx; the same for walls and spheres) it runs the validation cases the floor
can change, and two drag points, and prints one JSON line per run:

    NUMBA_NUM_THREADS=1 mpiexec -n 2 .venv/bin/python scripts/studies/floor_study.py 0.25 0.5 0.75 \
        > docs/data/floor-study.jsonl
"""

import json
import sys

from mpi4py import MPI

from sphve.validation.cases import run_case
from sphve.validation.sphere_cases import DRAG, drag_run

CHANNEL = ("poiseuille-startup", "poiseuille-newtonian", "couette-startup")
SPHERE = ("sphere-rotation-newtonian", "sphere-settling")
DRAG_POINTS = ((0.125, 16), (0.064, 30))  # a/dx ~ 5 and ~ 7.5


def main(floors):
    comm = MPI.COMM_WORLD
    for f in floors:
        rows = []
        for case in CHANNEL:
            r = run_case(case, comm, overrides=[f"walls.d_floor={f}"])
            rows.append({"case": case, "error": r["error"]})
        for case in SPHERE:
            r = run_case(case, comm, overrides=[f"spheres.0.d_floor={f}"])
            row = {"case": case, "error": r["error"]}
            if "lateral_force" in r:
                row["lateral_force"] = r["lateral_force"]
            rows.append(row)
        for phi, cells in DRAG_POINTS:
            over = [f"spheres.0.d_floor={f}"]
            _, r = drag_run("periodic-array-drag", comm, phi, cells, over, DRAG["t_end"])
            rows.append({"case": "periodic-array-drag", "phi": phi, "a/dx": r["a/dx"],
                         "signed_error": r["signed_error"]})
        if comm.rank == 0:
            for row in rows:
                print(json.dumps({"d_floor": f, **row}), flush=True)


if __name__ == "__main__":
    main([float(a) for a in sys.argv[1:]] or [0.25, 0.5, 0.75])
