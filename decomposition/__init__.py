"""Physics-free parallel layer: Cartesian domain decomposition, ghost halos and particle migration.

Everything works on plain numpy arrays and an explicit communicator, so the physics reads like serial code.
"""

from .domain import Decomposition, DecompositionError
from .halo import Halo
from .migrate import migrate

__all__ = ["Decomposition", "DecompositionError", "Halo", "migrate"]
