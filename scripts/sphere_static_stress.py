"""The static stress of one sphere (a/dx = 4) in a fluid at rest at its background pressure, against the
orientation of its shells (turned about y by ``tilt``): a uniform pressure should leave sigma_zx = N1 = N2
= 0.
What it prints is the discretisation's share of a suspension's stress (docs/validation.md).

    NUMBA_NUM_THREADS=2 python scripts/sphere_static_stress.py
"""

import numpy as np
from mpi4py import MPI

from sphve.scene import load_scene
from sphve.simulation import Simulation


def main():
    over = ["shear.rate=1e-9", "domain.jitter=0.0", "spheres=[{centre=[0.25, 0.25, 0.25], radius=0.1}]"]
    phi = 4 / 3 * np.pi * 0.1**3 / 0.5**3
    print(f"one sphere a = 0.1 (a/dx = 4) in a 0.5 box (phi = {phi:.4f}) at rest; eta rate would be 0.1")
    for tilt in (0.0, 0.35, 0.7, 1.05, 1.4):
        sim = Simulation(load_scene("bulk-shear-newtonian", over), MPI.COMM_SELF)
        s = sim.spheres
        s.quat[0] = [np.cos(tilt / 2), 0.0, np.sin(tilt / 2), 0.0]
        s.refresh(sim.p)
        s.place(sim.p["x"], sim.p["v"], sim.p["body"], sim.p["gid"], s.rows)
        sim.evaluate_rates()
        T = sim.stress()["total"]
        print(f"tilt {tilt:4.2f}: sigma_zx {T[2, 0]:+.6f} sigma_xz {T[0, 2]:+.6f} "
              f"N1 {T[0, 0] - T[2, 2]:+.6f} N2 {T[2, 2] - T[1, 1]:+.6f} (p_0 = {-np.trace(T) / 3:.4f})")


if __name__ == "__main__":
    main()
