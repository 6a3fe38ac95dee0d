"""A free sphere at mid-box of a sheared Newtonian box (Lees-Edwards, L = 17 dx, a/dx = 4, the
dilute-suspension-viscosity set-up) with a chosen fluid-fluid viscous form: its spin Omega_y / rate
(torque-free Stokes value 1/2) and the total sigma_zx, sigma_xz after a strain of 0.86.

    NUMBA_NUM_THREADS=1 mpiexec -n 2 python scripts/studies/le_sphere_spin.py hu-adams
    NUMBA_NUM_THREADS=1 mpiexec -n 2 python scripts/studies/le_sphere_spin.py morris
"""

import sys

from mpi4py import MPI

from sphve.core.simulation import Simulation
from sphve.run.loop import advance_guarded
from sphve.validation.suspension_cases import _box


def main():
    form = sys.argv[1] if len(sys.argv) > 1 else "hu-adams"
    comm = MPI.COMM_WORLD
    sim = Simulation(_box(17, True, [f"fluid.viscous_form='{form}'"]), comm)
    sim.initialise()
    advance_guarded(sim, 0.86)
    T = sim.stress()["total"]
    if comm.rank == 0:
        print(f"{form}: t = {sim.t:.3f}, Omega_y / rate = {sim.spheres.omega[0, 1]:.4f}, "
              f"sigma_zx = {T[2, 0]:.5f}, sigma_xz = {T[0, 2]:.5f}")


if __name__ == "__main__":
    main()
