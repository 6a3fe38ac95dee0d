"""The rigid-body coupling term: the SPH force and torque on each sphere (Eq. 7), summed over ranks."""


class RigidCoupling:
    """Registered when a scene has spheres."""

    def bodies(self, sim, solid_force):
        """Sum this rank's forces on its sphere particles into [F, T] per sphere, then one Allreduce."""
        p, s = sim.p, sim.spheres
        with sim.timers("rigid bodies"):
            local = s.local_force_torque(p["x"], solid_force, p["body"], s.rows)
        with sim.timers("reductions"):
            s.set_force_torque(sim.decomp.sum(local))  # one Allreduce for all spheres
