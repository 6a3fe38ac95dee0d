"""The static stress of one sphere (a/dx = 4) in a fluid at rest at its background pressure, against the
orientation of its shells (turned about y by ``tilt``), for both shell placements and for a centre on a
lattice vertex and off it: a uniform pressure should leave sigma_zx = N1 = N2 = 0.
What it prints is the discretisation's share of a suspension's stress (docs/validation.md).

    NUMBA_NUM_THREADS=2 python scripts/studies/sphere_static_stress.py
"""

import numpy as np

from sphve.validation.suspension_cases import static_sphere_stress


def main():
    phi = 4 / 3 * np.pi * 0.1**3 / 0.5**3
    print(f"one sphere a = 0.1 (a/dx = 4) in a 0.5 box (phi = {phi:.4f}) at rest; eta rate would be 0.1")
    for shells in ("rings", "fibonacci"):
        for c in (0.25, 0.2613):
            worst = 0.0
            print(f"shells = {shells!r}, centre ({c}, {c}, {c}):")
            for tilt in (0.0, 0.35, 0.7, 1.05, 1.4):
                T = static_sphere_stress(tilt, c, shells)
                p0 = -np.trace(T) / 3
                parts = (T[2, 0], T[0, 2], T[0, 0] - T[2, 2], T[2, 2] - T[1, 1])
                worst = max(worst, max(abs(v) for v in parts) / (p0 * phi))
                print(f"  tilt {tilt:4.2f}: sigma_zx {parts[0]:+.6f} sigma_xz {parts[1]:+.6f} "
                      f"N1 {parts[2]:+.6f} N2 {parts[3]:+.6f} (p_0 = {p0:.4f})")
            print(f"  largest |sigma_zx|, |sigma_xz|, |N1|, |N2| over the tilts: {worst:.2e} p_0 phi")


if __name__ == "__main__":
    main()
