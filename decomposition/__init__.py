"""sphve's parallel layer, physics-free: Cartesian domain decomposition, ghost halos and particle migration.

A top-level package of the sphve distribution (installed with it), kept apart from `sphve` so that it knows
nothing about SPH, in the spirit of PPM/OpenFPM: everything works on plain numpy arrays and an explicit
communicator, so the physics reads like serial code and never calls MPI itself.
"""

from .balance import imbalance
from .domain import Decomposition, DecompositionError
from .halo import Halo
from .migrate import exchange_rows, migrate
from .reduce import first_message, ranks_on_node
from .shear import LeesEdwards

__all__ = ["Decomposition", "DecompositionError", "Halo", "LeesEdwards", "exchange_rows", "first_message",
           "imbalance", "migrate", "ranks_on_node"]
