"""Counts of what a rank sends, by kind (ghost halo, migration, collectives): the inputs of a
latency-bandwidth model of the step (scripts/comm_counts.py, scripts/scaling_model.py)."""

from dataclasses import asdict, dataclass, fields


@dataclass
class CommStats:
    """Messages and bytes this rank sent since the last reset. Halo: one message per non-local stage of
    each exchange (positions at set-up, every refresh and every put); migration: the rows that left and the
    number of ranks they went to; collectives: reductions, gathers, the migration's Alltoall/Alltoallv."""

    halo_messages: int = 0
    halo_bytes: int = 0
    migrations: int = 0
    migration_rows: int = 0
    migration_bytes: int = 0
    migration_peers: int = 0
    collectives: int = 0
    collective_bytes: int = 0

    def halo(self, nbytes):
        self.halo_messages += 1
        self.halo_bytes += int(nbytes)

    def collective(self, nbytes):
        self.collectives += 1
        self.collective_bytes += int(nbytes)

    def reset(self):
        for f in fields(self):
            setattr(self, f.name, 0)

    def as_dict(self):
        return asdict(self)
