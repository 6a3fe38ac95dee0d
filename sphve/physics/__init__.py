"""Numba kernels, one family of equation terms per module; they take arrays and scalars only."""
