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
    """Shear boundaries: images across the ``gradient`` boundary slide along ``flow`` at ``rate`` L_g, from
    the offset ``origin_offset`` at time ``origin_time`` (both 0 unless it was reversed: `reversed`)."""

    rate: float
    flow: int = 0
    gradient: int = 2
    origin_time: float = 0.0
    origin_offset: float = 0.0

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
        s = math.fmod(self.origin_offset + self.rate * length[self.gradient] * (t - self.origin_time),
                      length[self.flow])
        return s + length[self.flow] if s < 0 else s

    def reversed(self, length, t):
        """The same boundaries sheared the other way from time t on, the offset continuous at t."""
        return LeesEdwards(-self.rate, self.flow, self.gradient, float(t), self.offset(length, t))

    def jump(self, length):
        """The velocity difference along the flow between an image one gradient length up and its source."""
        return self.rate * length[self.gradient]
