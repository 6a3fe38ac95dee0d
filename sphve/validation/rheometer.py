"""A rheometer: a phi x Wi grid of Lees-Edwards suspensions, several seeds, each point beside a matrix-only
run of the same fluid, box and lattice (`sphve rheology`, issue 33).

Lengths are in sphere radii a, times in 1/rate: the box is ``box_a`` a on a side, dx = a / ``a_dx``, the
particle Reynolds number Re_a = rho rate a^2 / eta sets eta, and c_s gives Ma = rate L / (2 c_s) = MACH. The
fluid is Newtonian for Wi = 0, else Oldroyd-B with ``beta`` and lambda = Wi / rate. Each run averages the
stress tensor (`Simulation.stress`, by parts) over a strain window after a start-up, with the standard error
of 5 block averages. One row per run, appended to a JSON-lines file as soon as the run ends: a rerun of the
same command skips the points whose rows are there (a smoke run's rows, ``"result": "smoke"``, are run
again). With a state folder (`Pieces`, ``--state``) a point is also restartable within itself: on a signal,
after a wall-time piece or every ``--checkpoint-wall`` seconds its simulation and its samples so far are
saved, and the next run of the same point continues from them, to the same row as a run in one go.

Conventions: 1 = flow (x), 2 = gradient (z), 3 = vorticity (y): Sigma_11 = sigma_xx, Sigma_22 = sigma_zz,
Sigma_33 = sigma_yy, N1 = Sigma_11 - Sigma_22, N2 = Sigma_22 - Sigma_33. A suspension row divides by its
matrix row's sigma_zx (eta_r, N1/(eta_m rate), N2/(eta_m rate)) and keeps every part of
`Simulation.stress` (`suspension_cases.sample_stress`).
The particle pressure is -trace/3 of the "particle" part (the fluid-sphere pairs' stresslet plus
lubrication and repulsion) less its value at t = 0 (``particle_pressure_rest``): the fluid next to the
shells can sit off the mean pressure (0.26 p_0 phi for a sphere on an unjittered lattice after one
evaluation, tests/unit/test_lees_edwards.py), an offset that the flow's own particle pressure, O(eta rate)
at phi 0.3, would not stand out of. The pair statistics of the spheres over the window
(`PairStatistics`): g(r) and, in the shear plane, the angular distribution of the near pairs.
"""

import hashlib
import json
import os
import time
from dataclasses import asdict, dataclass

import numpy as np

from ..analysis.statistics import block_average, block_means
from ..core.simulation import Simulation
from ..scene import load_scene
from .suspension_cases import BLOCKS, PARTS, SampleProgress, sample_stress

#: The sphere radius of every point (the built-in suspension-rheology scene's), the Mach number, rho.
RADIUS = 0.0625
MACH = 0.025
RHO = 1.0
#: Strain between stress samples.
SAMPLE = 0.02
#: g(r): centre distances r/a in [2, GR_MAX) in GR_BINS bins; near pairs (r/a < NEAR) in the shear plane
#: (|dy| < a) by their angle in the x-z plane, atan2(dz, dx) folded into [0, pi), in ANGLE_BINS bins.
GR_MAX, GR_BINS, NEAR, ANGLE_BINS = 4.0, 40, 2.5, 18


class PairStatistics:
    """Sphere pair counts over the samples of a window (centres replicated on every rank: no communication),
    minimum image with the Lees-Edwards offset: g(r) and the shear-plane angles of the near pairs; and the
    spheres' mean spin about the vorticity axis y (a free sphere in dilute shear turns at rate / 2)."""

    def __init__(self, sim):
        self.sim, self.samples = sim, 0
        self.radial = np.zeros(GR_BINS)
        self.angle = np.zeros(ANGLE_BINS)
        self.spin = []

    def __call__(self):
        """Count the pairs of the current state."""
        from ..core.geometry import minimum_image

        s = self.sim.spheres
        if s is None:
            return
        self.spin.append(float(np.mean(s.omega[:, 1])))
        if len(s.centre) < 2:
            return
        a = self.sim.scene.spheres[0].radius
        i, j = np.triu_indices(len(s.centre), 1)
        d = minimum_image(s.centre[j] - s.centre[i], s.box_length, s.periodic, s.offset) / a
        r = np.sqrt(np.einsum("ij,ij->i", d, d))
        self.radial += np.histogram(r, GR_BINS, (2.0, GR_MAX))[0]
        near = (r < NEAR) & (np.abs(d[:, 1]) < 1.0)
        theta = np.mod(np.arctan2(d[near, 2], d[near, 0]), np.pi)
        self.angle += np.histogram(theta, ANGLE_BINS, (0.0, np.pi))[0]
        self.samples += 1

    def state(self):
        """The counts so far, JSON-ready (a point run in pieces saves them)."""
        return {"samples": self.samples, "radial": list(self.radial), "angle": list(self.angle),
                "spin": list(self.spin)}

    def restore(self, state):
        """Take back the counts of `state`."""
        self.samples = int(state["samples"])
        self.radial, self.angle = np.asarray(state["radial"]), np.asarray(state["angle"])
        self.spin = list(state["spin"])

    def row(self):
        """g(r) at the bin centres (pairs over the ideal gas's in the same shells) and the angle counts."""
        n = len(self.sim.scene.spheres)
        a = self.sim.scene.spheres[0].radius
        edges = np.linspace(2.0, GR_MAX, GR_BINS + 1)
        shell = 4.0 / 3.0 * np.pi * (edges[1:] ** 3 - edges[:-1] ** 3) * a**3
        ideal = max(self.samples, 1) * 0.5 * n * (n - 1) * shell / float(np.prod(self.sim.decomp.length))
        spin = np.asarray(self.spin) / (0.5 * self.sim.scene.shear.rate)
        with np.errstate(invalid="ignore"):  # one sphere has no pairs: g undefined (NaN, null in the row)
            g = self.radial / ideal
        return {"spin_over_half_rate": float(spin.mean()) if len(spin) else None,
                "spin_over_half_rate_error": block_average(spin, BLOCKS)[1] if len(spin) >= BLOCKS else None,
                "r_over_a": list(0.5 * (edges[1:] + edges[:-1])), "g": list(g),
                "samples": self.samples, "near_r_over_a": NEAR,
                "angle": list(np.linspace(0.0, np.pi, ANGLE_BINS + 1)[:-1] + 0.5 * np.pi / ANGLE_BINS),
                "angle_counts": [int(c) for c in self.angle]}


@dataclass(frozen=True)
class Point:
    """One run of the grid: ``kind`` "matrix" (the fluid alone) or "suspension"; phi and seed are 0 for the
    matrix. ``strain`` = (start-up, window) in units of strain."""

    kind: str
    wi: float
    phi: float
    seed: int
    a_dx: float
    box_a: float
    re: float
    beta: float
    strain: tuple

    def key(self):
        """What identifies the point's row in the output file (the restart skips rows with this key)."""
        return json.dumps(asdict(self), sort_keys=True)

    def matrix(self):
        """The matrix-only point of this point's fluid, box and lattice."""
        return Point("matrix", self.wi, 0.0, 0, self.a_dx, self.box_a, self.re, self.beta, self.strain)


def default_strain(wi):
    """(start-up, window) in strain: 1 + 2 for a Newtonian matrix, after max(3, 3 Wi) for 3 more with a
    polymer (its start-up decays over a few lambda)."""
    return (1.0, 2.0) if wi == 0 else (max(3.0, 3.0 * wi), 3.0)


def grid(phis, wis, seeds, a_dx, box_a, re, beta, strain=None):
    """The points of the grid in run order: for each Wi its matrix run, then every (phi, seed)."""
    out = []
    for wi in wis:
        st = tuple(strain) if strain is not None else default_strain(wi)
        m = Point("matrix", float(wi), 0.0, 0, float(a_dx), float(box_a), float(re), float(beta), st)
        out.append(m)
        out += [Point("suspension", m.wi, float(phi), int(s), m.a_dx, m.box_a, m.re, m.beta, st)
                for phi in phis for s in seeds]
    return out


def overrides(point, extra=()):
    """(scene name, overrides) of a point: the suspension-rheology scene or the fluid alone, at its size;
    ``extra`` (--set) goes to both, but for the suspension.* keys, which the matrix has no table for."""
    a = RADIUS
    dx = a / point.a_dx
    size = point.box_a * a
    eta = RHO * a * a / point.re  # rate 1
    fluid = ["fluid.beta=0.0", "fluid.relaxation_time=0.0"] if point.wi == 0 else \
        [f"fluid.beta={point.beta!r}", f"fluid.relaxation_time={point.wi!r}"]
    common = [f"domain.size=[{size!r}, {size!r}, {size!r}]", f"domain.dx={dx!r}", f"fluid.eta={eta!r}",
              f"fluid.rho={RHO!r}", f"fluid.c_s={size / (2 * MACH)!r}", "shear.rate=1.0",
              f"time.t_end={sum(point.strain)!r}", *fluid]
    if point.kind == "matrix":  # the suspension's fluid model (Hu-Adams), lattice and box, no spheres
        return "bulk-shear-newtonian", common + ["fluid.viscous_form='hu-adams'", "domain.jitter=0.1",
                                                 *(e for e in extra if not e.startswith("suspension."))]
    return "suspension-rheology", common + [f"suspension.phi={point.phi!r}", f"suspension.radius={a!r}",
                                            f"suspension.seed={point.seed}"] + list(extra)


class PieceStop(Exception):
    """A point's run stopped with its state saved (`Pieces`): ``reason`` ("SIGTERM", "SIGUSR1", "piece"),
    ``code`` the exit status that says so (128 + the signal, as `sphve run`; `PIECE_EXIT` for a piece)."""

    def __init__(self, message, reason, code):
        super().__init__(message)
        self.reason, self.code = reason, code


class StateError(ValueError):
    """A point's saved state that this run cannot take up (``str()`` names the file and what to do)."""


#: The exit status of `sphve rheology` whose wall-time piece ended with a point's state saved (EX_TEMPFAIL:
#: run the same command again to continue).
PIECE_EXIT = 75


class Pieces:
    """Runs a point in pieces: its state in ``folder`` (the simulation's checkpoint, `io.checkpoint`, and
    beside it a JSON file with the samples and pair counts so far, the rest offset and the wall time spent)
    is saved when a SIGTERM or SIGUSR1 arrives (``signals``, a `run.signals.StopSignals`), when ``piece``
    seconds of wall time have passed since this object was made, when ``until(sim)`` is true (the same on
    every rank), and every ``wall_every`` seconds without stopping; `measure` takes it up at the next run of
    the same point and removes it when the point's row is done. Decided on every rank alike: the flags and
    rank 0's clock are summed over the ranks after every step (one small reduction)."""

    def __init__(self, folder, signals=None, piece=None, wall_every=None, until=None):
        self.folder, self.signals, self.until = folder, signals, until
        self.t0 = time.perf_counter()
        self.piece = piece
        self.wall_every = wall_every
        self.next_save = self.t0 + wall_every if wall_every else None
        os.makedirs(folder, exist_ok=True)

    def stem(self, point):
        """The file name stem of a point's state (a hash of its key)."""
        return os.path.join(self.folder, "point-" + hashlib.sha1(point.key().encode()).hexdigest()[:12])

    def load(self, point, extra, scene, comm):
        """(sim, saved dict) of the point's saved state, or None when there is none; a state saved with
        other --set values is refused (`StateError`, naming the file)."""
        path = self.stem(point) + ".json"
        if not os.path.exists(path):
            return None
        with open(path) as f:
            saved = json.load(f)
        if saved["key"] != point.key() or saved["set"] != list(extra):
            raise StateError(f"{path}: a saved state of this point with --set {saved['set']}, not "
                             f"{list(extra)}: run with the same --set, or delete it to start the point again")
        sim = Simulation.from_checkpoint(os.path.join(self.folder, saved["checkpoint"]), scene, comm)
        return sim, saved

    def watch(self, point, extra, keep):
        """The per-step callable of `sample_stress`: save (``keep()`` gives the JSON part) and maybe stop."""
        from ..run.signals import CAUGHT, name_of

        def each(sim):
            now = time.perf_counter()
            rank0 = sim.decomp.rank == 0
            piece = self.piece is not None and rank0 and now - self.t0 >= self.piece
            wall = self.next_save is not None and rank0 and now >= self.next_save
            until = self.until is not None and bool(self.until(sim))
            sig = self.signals.flags() if self.signals is not None else [0, 0]
            term, usr1, piece, wall = (int(f) > 0 for f in sim.decomp.sum(
                np.array(sig + [int(piece), int(wall)], dtype=np.int64)))
            if not (term or usr1 or piece or wall or until):
                return
            self.save(sim, point, extra, keep())
            if wall:
                self.next_save = time.perf_counter() + self.wall_every
            if term or usr1:
                signum = CAUGHT[0] if term else CAUGHT[1]
                raise PieceStop(f"{name_of(signum)} at t = {sim.t:.6g}: state saved", name_of(signum),
                                128 + int(signum))
            if piece or until:
                raise PieceStop(f"piece ended at t = {sim.t:.6g}: state saved", "piece", PIECE_EXIT)

        return each

    def save(self, sim, point, extra, state):
        """Write the checkpoint under a name with its step, then the JSON that names it (so a crash between
        the two leaves the last pair whole), then remove the older checkpoints of the point. Collective."""
        from ..io.checkpoint import write_checkpoint
        from ..scene import scene_to_dict

        stem = self.stem(point)
        h5 = f"{os.path.basename(stem)}-step{sim.step_count}.h5"
        write_checkpoint(sim, os.path.join(self.folder, h5), "rheology", scene_to_dict(sim.scene))
        if sim.decomp.rank == 0:
            body = dict(state, key=point.key(), set=list(extra), checkpoint=h5, t=sim.t, step=sim.step_count)
            with open(stem + ".json.tmp", "w") as f:
                json.dump(body, f)
            os.replace(stem + ".json.tmp", stem + ".json")
            self._remove(stem, keep=h5)
        sim.decomp.barrier()

    def done(self, point):
        """Remove the point's state (its row is written)."""
        stem = self.stem(point)
        if os.path.exists(stem + ".json"):
            os.remove(stem + ".json")
        self._remove(stem)

    def _remove(self, stem, keep=None):
        base = os.path.basename(stem) + "-step"
        for name in os.listdir(self.folder):
            if name.startswith(base) and name != keep:
                os.remove(os.path.join(self.folder, name))


def measure(point, comm, extra=(), pieces=None):
    """Run one point; its row (without the matrix ratios, `with_matrix` adds them). ``pieces``: a `Pieces`
    that saves the point's state and takes it up again (None: in one go)."""
    from ..run import smoke

    name, over = overrides(point, extra)
    t0 = time.perf_counter()
    scene = load_scene(name, over)
    if smoke.active():
        pieces = None  # a smoke run's coarsened scene is not the point's: neither saved nor taken up
    saved = pieces.load(point, extra, scene, comm) if pieces is not None else None
    if saved is None:
        sim = Simulation(scene, comm)
        sim.initialise()
        rest = -float(np.trace(sim.stress()["particle"])) / 3.0  # the shells' rest offset (module doc)
        before = {"wall_s": 0.0, "core_h": 0.0, "pieces": 0}
        progress, pairs = SampleProgress(), PairStatistics(sim)
    else:
        sim, state = saved
        rest = state["rest"]
        before = {k: state[k] for k in ("wall_s", "core_h", "pieces")}
        progress = SampleProgress(state["rows"], state["window_started"], state["target"])
        pairs = PairStatistics(sim)
        pairs.restore(state["pairs"])
        short = [t for t in sim.terms if hasattr(t, "restore_virial")]
        if short:
            short[0].restore_virial(state["lubrication_average"])
    each = None
    if pieces is not None:
        def keep():
            wall = time.perf_counter() - t0
            short = [t for t in sim.terms if hasattr(t, "virial_state")]
            return {**progress.state(), "pairs": pairs.state(), "rest": rest,
                    "lubrication_average": short[0].virial_state() if short else None,
                    "wall_s": before["wall_s"] + wall, "pieces": before["pieces"] + 1,
                    "core_h": before["core_h"] + wall * comm.Get_size() / 3600.0}

        each = pieces.watch(point, extra, keep)
    parts = sample_stress(sim, point.strain[0], point.strain[1], SAMPLE, observe=pairs, each=each,
                          progress=progress)
    wall = time.perf_counter() - t0
    tot = parts["total"]
    row = {"point": asdict(point), "key": point.key(), "set": list(extra),
           "sigma_zx": tot["zx"][0], "sigma_zx_error": tot["zx"][1],
           "Sigma_11": tot["xx"][0], "Sigma_11_error": tot["xx"][1], "Sigma_22": tot["zz"][0],
           "Sigma_22_error": tot["zz"][1], "Sigma_33": tot["yy"][0], "Sigma_33_error": tot["yy"][1],
           "N1": tot["N1"][0], "N1_error": tot["N1"][1], "N2": tot["N2"][0], "N2_error": tot["N2"][1],
           "parts": {p: {c: list(v) for c, v in d.items()} for p, d in parts.items()},
           "spheres": len(sim.scene.spheres), "particles": sim.n_total(), "steps": sim.step_count,
           "dt": sim.dt, "ranks": comm.Get_size(), "wall_s": round(before["wall_s"] + wall, 1),
           "core_h": round(before["core_h"] + wall * comm.Get_size() / 3600.0, 4)}
    # the window's samples of the total sigma_zx: a suspension and its matrix share the lattice and the sample
    # strains, so `with_matrix` can block their ratio pairwise (the lattice's own signal cancels in it)
    row["series_zx"] = [float(v) for v in np.asarray(progress.rows)[:, PARTS.index("total"), 0]]
    if before["pieces"]:
        row["pieces"] = before["pieces"] + 1
    if sim.scene.spheres:
        volume = float(sim.decomp.length.prod())
        row["phi_actual"] = len(sim.scene.spheres) * sim.scene.spheres[0].volume / volume
        p, pe = parts["particle"]["p"]
        row.update(particle_pressure=p - rest, particle_pressure_error=pe, particle_pressure_rest=rest,
                   pairs=pairs.row())
    return row


def with_matrix(row, ref):
    """The suspension row's ratios to its matrix row: eta_r, N1 and N2 over the matrix's sigma_zx (eta_r's
    error with both runs' errors), and the particle-induced polymer shear stress (the polymer part's sigma_zx
    less the matrix's)."""
    z, ze = ref["sigma_zx"], ref["sigma_zx_error"]
    r = row["sigma_zx"] / z
    out = dict(row, matrix_key=ref["key"], eta_r=r,
               eta_r_error=abs(r) * float(np.hypot(row["sigma_zx_error"] / row["sigma_zx"], ze / z)),
               N1_over_matrix=row["N1"] / z, N1_over_matrix_error=row["N1_error"] / abs(z),
               N2_over_matrix=row["N2"] / z, N2_over_matrix_error=row["N2_error"] / abs(z))
    paired = paired_ratio_error(row.get("series_zx"), ref.get("series_zx"))
    if paired is not None:
        out["eta_r_error_paired"] = paired
    if "particle_pressure" in row:
        out.update(particle_pressure_over_matrix=row["particle_pressure"] / z,
                   particle_pressure_over_matrix_error=row["particle_pressure_error"] / abs(z))
    out["polymer_induced_zx"] = row["parts"]["polymer"]["zx"][0] - ref["parts"]["polymer"]["zx"][0]
    return out


def paired_ratio_error(sus, mat, blocks=BLOCKS):
    """The standard error of mean(sus)/mean(mat) from ``blocks`` paired block means of two series sampled at
    the same strains (the ratio linearised block by block, so what the two share cancels); None unless both
    have the same length of at least ``blocks``."""
    if sus is None or mat is None or len(sus) != len(mat) or len(sus) < blocks:
        return None
    s = block_means(sus, blocks)
    m = block_means(mat, blocks)
    r = s.mean() / m.mean()
    d = (s - r * m) / m.mean()
    return float(d.std(ddof=1) / np.sqrt(blocks))


def done_rows(path):
    """{key: row} of the finished rows already in the output file (none if it does not exist; the rows of a
    shortened smoke run, ``"result": "smoke"``, do not count)."""
    if not path or not os.path.exists(path):
        return {}
    with open(path) as f:
        rows = (json.loads(ln) for ln in f if ln.strip())
        return {r["key"]: r for r in rows if "key" in r and r.get("result") != "smoke"}
