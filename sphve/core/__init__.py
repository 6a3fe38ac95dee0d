"""The core: a `simulation.Simulation` over the particle state (`state`), the scene's coefficients
(`model`), the lattice, kernel, cell lists and geometry, the integrator and the time-step limits."""
