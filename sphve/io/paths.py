"""Output paths of a run, checked on every rank before the first step.

Every problem (``--out`` an existing file, a folder that cannot be made or written, a missing sub-folder of
``output.file``, an existing result without ``--overwrite``) is found before any output is written; the
ranks agree on the first message collectively and raise `OutputPathError` together, so the command ends
with one line and exit 2 on every rank (no rank left waiting for a failed one).
"""

import os
import shutil
import tempfile

from decomposition import first_message

from ..scene.schema import CHECKPOINT_FILE, GUARD_CHECKPOINT
from .h5md import segment_dir
from .xdmf import sidecar_path


class OutputPathError(ValueError):
    """An output path that cannot be used; ``str()`` is one line naming the path."""


def result_files(out_dir, scene):
    """Every path a run of ``scene`` writes in ``out_dir``: (particle index files, all paths: those, the
    per-body file, their segment folders and sidecars, the checkpoint)."""
    files = [os.path.join(out_dir, f) for f in [scene.output.file] + [w.file for w in scene.writers]]
    paths = []
    for f in files:
        paths += [f, segment_dir(f), sidecar_path(f)]
    bodies = os.path.join(out_dir, scene.output.bodies_file)
    paths += [bodies, segment_dir(bodies)]
    paths += [os.path.join(out_dir, CHECKPOINT_FILE), os.path.join(out_dir, GUARD_CHECKPOINT)]
    return files, paths


def _rank0_prepare(out_dir, files, paths, overwrite, keep):
    """Make ``out_dir``, probe that it is writable, refuse or clear existing results (rank 0)."""
    if os.path.exists(out_dir) and not os.path.isdir(out_dir):
        return f"--out {out_dir}: exists and is not a directory"
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as exc:
        return f"--out {out_dir}: cannot create the output folder ({exc.strerror or exc})"
    try:
        fd, probe = tempfile.mkstemp(prefix=".sphve-probe-", dir=out_dir)
        os.close(fd)
        os.remove(probe)
    except OSError as exc:
        return f"--out {out_dir}: the output folder is not writable ({exc.strerror or exc})"
    for f in paths:  # the output files and their siblings (segment folders, sidecars)
        parent = os.path.dirname(f)
        if not os.path.isdir(parent):
            return f"{f}: its folder {parent} does not exist (output files go into existing folders of --out)"
    existing = [p for p in paths if os.path.lexists(p) and p not in keep]
    if existing and not overwrite:
        return (f"{existing[0]} exists: pass --overwrite to replace the results in {out_dir}, or "
                f"--restart {os.path.join(out_dir, CHECKPOINT_FILE)} to continue them")
    for p in existing:
        try:
            if os.path.isdir(p) and not os.path.islink(p):
                shutil.rmtree(p)
            else:
                os.remove(p)
        except OSError as exc:
            return f"{p}: cannot remove it for --overwrite ({exc.strerror or exc})"
    return None


def prepare_output(comm, out_dir, scene, overwrite=False, keep=()):
    """Check and prepare ``out_dir`` for ``scene`` on every rank of ``comm``; returns the main index path.

    ``keep``: existing paths a restart appends to (not refused, not removed). Collective; raises
    `OutputPathError` on every rank when any rank finds a problem. Runs before the particles are built.
    """
    files, paths = result_files(out_dir, scene)
    msg = None
    rank = comm.Get_rank()
    if rank == 0:
        try:
            msg = _rank0_prepare(out_dir, files, paths, overwrite, set(keep))
        except OSError as exc:  # anything else the file system says
            msg = f"--out {out_dir}: {exc}"
    msg = first_message(comm, msg)
    if msg is None:  # every rank sees the folder (a node-local path would fail here)
        if not os.path.isdir(out_dir) or not os.access(out_dir, os.W_OK | os.X_OK):
            msg = f"--out {out_dir}: not a writable folder on rank {rank} (is it on a shared file system?)"
        msg = first_message(comm, msg)
    if msg is not None:
        raise OutputPathError(msg)
    return files[0]
