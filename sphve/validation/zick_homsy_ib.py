"""Independent check of which force Zick & Homsy's drag coefficient K refers to (docs/validation.md).

A fixed sphere in a periodic cube, solved by a second method that shares nothing with sphve: Stokes flow
on an FFT grid, the sphere a shell of Gaussian-regularised point forces (an immersed boundary) found by
conjugate gradients so that the shell is at rest, with the cell-mean velocity U imposed. The point forces
sum to the total force G L^3 that the mean pressure gradient G puts on the sphere, so the script prints
K_total = G L^3 / (6 pi eta a U).

The regularisation makes the shell hydrodynamically larger than its marker radius, by c sigma. c is
calibrated on a dilute array (phi = 0.008, where K_total and (1 - phi) K_total differ by 0.8%), then the
dense array (phi = 0.125) is run with the markers at a - c sigma. If K_total there matches the table
(4.292) rather than (1 - phi) times it (3.76), Zick & Homsy's F is the total force, and a run driven by a
body force on the fluid alone, where the sphere carries rho g V_fluid = (1 - phi) G L^3, must divide its
sphere force by (1 - phi).

    .venv/bin/python -m sphve.validation.zick_homsy_ib        # about 4 minutes on one core
"""

import argparse
import math

import numpy as np

from .analytic import cubic_array_drag


def grid(phi, per_radius):
    """Cell side L (sphere radius 1), grid points n per side and spacing h = L/n of the array at phi."""
    L = (4.0 * math.pi / (3.0 * phi)) ** (1.0 / 3.0)
    n = int(round(L * per_radius))
    return L, n, L / n


def k_total(phi, per_radius, marker_radius, sigma_cells=1.0, spacing_cells=1.6, tol=1e-5):
    """K_total of a sphere of radius 1 at volume fraction phi, grid spacing about 1/per_radius."""
    L, n, h = grid(phi, per_radius)
    sig = sigma_cells * h
    m = int(4.0 * math.pi * marker_radius**2 / (spacing_cells * h) ** 2)
    i = np.arange(m) + 0.5
    th = np.arccos(1.0 - 2.0 * i / m)
    ph = math.pi * (1.0 + 5.0**0.5) * i
    x = marker_radius * np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], 1) + L / 2
    w = int(math.ceil(4.0 * sig / h))
    offs = np.arange(-w, w + 1)
    base = np.floor(x / h).astype(int)
    idx = [base[:, k, None] + offs[None, :] for k in range(3)]
    wt = [np.exp(-((idx[k] * h - x[:, k, None]) ** 2) / (2 * sig * sig)) / math.sqrt(2 * math.pi * sig * sig)
          for k in range(3)]
    im = [j % n for j in idx]
    flat = (im[0][:, :, None, None] * n * n + im[1][:, None, :, None] * n
            + im[2][:, None, None, :]).reshape(m, -1)
    weight = (wt[0][:, :, None, None] * wt[1][:, None, :, None] * wt[2][:, None, None, :]).reshape(m, -1)
    k1 = 2.0 * math.pi * np.fft.fftfreq(n, h)
    kv = np.meshgrid(k1, k1, k1, indexing="ij")
    k2 = kv[0] ** 2 + kv[1] ** 2 + kv[2] ** 2
    k2[0, 0, 0] = 1.0

    def shell_velocity(f):
        """Marker velocities of the zero-mean periodic Stokes flow forced by marker forces f (eta = 1)."""
        g = [np.fft.fftn(np.bincount(flat.ravel(), (weight * f[:, c, None]).ravel(), n**3).reshape(n, n, n))
             for c in range(3)]
        kg = (kv[0] * g[0] + kv[1] * g[1] + kv[2] * g[2]) / k2
        out = []
        for c in range(3):
            uh = (g[c] - kv[c] * kg) / k2
            uh[0, 0, 0] = 0.0  # the k = 0 force is the one the mean pressure gradient balances
            out.append((weight * np.fft.ifftn(uh).real.ravel()[flat]).sum(1) * h**3)
        return np.stack(out, 1)

    b = np.zeros((m, 3))
    b[:, 0] = -1.0  # markers at rest in the cell-mean flow U = 1: A f = -U
    f = np.zeros_like(b)
    r = b.copy()
    p = r.copy()
    rr = (r * r).sum()
    bb = rr
    iterations = 0
    while iterations < 5000:
        iterations += 1
        ap = shell_velocity(p)
        alpha = rr / (p * ap).sum()
        f += alpha * p
        r -= alpha * ap
        rn = (r * r).sum()
        if rn < tol * tol * bb:
            break
        p = r + rn / rr * p
        rr = rn
    return -f[:, 0].sum() / (6.0 * math.pi), {"n": n, "markers": m, "cg_iterations": iterations, "sigma": sig}


def effective_radius(phi, k_measured):
    """Radius a_e for which a_e K_SA(phi a_e^3) equals the measured K of a unit-radius shell (bisection)."""
    lo, hi = 0.5, 1.5
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if mid * cubic_array_drag(phi * mid**3) < k_measured:
            lo = mid
        else:
            hi = mid
    return mid


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--per-radius", type=float, default=12.0, help="grid cells per sphere radius")
    args = ap.parse_args()
    from ..run import smoke

    args.per_radius = smoke.own_sizes(per_radius=(args.per_radius, 4.0))["per_radius"]  # SPHVE_SMOKE: coarse
    dilute, dense = 0.008, 0.125
    k_d, info = k_total(dilute, args.per_radius, 1.0)
    a_e = effective_radius(dilute, k_d)
    c = (a_e - 1.0) / info["sigma"]
    print(f"calibration phi = {dilute}: markers at a, K_total = {k_d:.4f} -> hydrodynamic radius "
          f"{a_e:.4f} a = a + {c:.3f} sigma ({info})")
    k_c, _ = k_total(dilute, args.per_radius, 1.0 - c * info["sigma"])
    print(f"check phi = {dilute}: markers at a - c sigma, K_total = {k_c:.4f}, "
          f"table {cubic_array_drag(dilute):.4f}")
    k_t, info_t = k_total(dense, args.per_radius, 1.0 - c * grid(dense, args.per_radius)[2])
    ref = cubic_array_drag(dense)
    print(f"phi = {dense}: markers at a - c sigma, K_total = {k_t:.4f}; Zick & Homsy {ref:.4f} "
          f"(ratio {k_t / ref:.4f}), (1 - phi) x Zick & Homsy {(1 - dense) * ref:.4f} "
          f"(ratio {k_t / ((1 - dense) * ref):.4f}) ({info_t})")


if __name__ == "__main__":
    main()
