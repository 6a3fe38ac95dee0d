"""Lees-Edwards boundaries: the periodic images across one boundary slide along another direction.

Physics-free: a shear is three numbers, the flow direction, the gradient direction and the rate. An image
one box length up the gradient direction sits at x + L_g e_g + s e_f and moves with v + rate L_g e_f, with
the offset s = rate L_g t wrapped into [0, L_f); one box length down, the opposite. The flow direction is
never split across ranks (`Decomposition` refuses such a grid), so every sheared image stays on the rank
that needs it, whatever the split along the other two directions: the halo exchanges the gradient
direction first, wraps the flow coordinate of the shifted rows, and the flow direction's own periodic
images then cover them too.
"""

import math
from dataclasses import dataclass

from .layout import AXES, DecompositionError


@dataclass(frozen=True)
class LeesEdwards:
    """Shear boundaries: images across the ``gradient`` boundary slide along ``flow`` at ``rate`` L_g."""

    rate: float
    flow: int = 0
    gradient: int = 2

    def __post_init__(self):
        if not math.isfinite(self.rate):
            raise DecompositionError(f"Lees-Edwards rate must be finite, got {self.rate!r}")
        for name, d in (("flow", self.flow), ("gradient", self.gradient)):
            if d not in (0, 1, 2):
                raise DecompositionError(f"Lees-Edwards {name} direction must be 0, 1 or 2, got {d!r}")
        if self.flow == self.gradient:
            raise DecompositionError(f"Lees-Edwards flow and gradient directions are both {AXES[self.flow]}")

    def offset(self, length, t):
        """The image offset along the flow at time t, wrapped into [0, L_f)."""
        s = math.fmod(self.rate * length[self.gradient] * t, length[self.flow])
        return s + length[self.flow] if s < 0 else s

    def jump(self, length):
        """The velocity difference along the flow between an image one gradient length up and its source."""
        return self.rate * length[self.gradient]
