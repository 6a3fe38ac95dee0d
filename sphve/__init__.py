"""sphve: MPI-parallel SPH for rigid spheres in an Oldroyd-B matrix (Vazquez-Quesada & Ellero, PoF)."""

__version__ = "0.1.0"
