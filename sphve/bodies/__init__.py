"""Rigid spheres: boundary-particle shells and rigid-body kinematics (physics.md 3.4, 3.5 and 6)."""
