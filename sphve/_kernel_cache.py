"""Where numba caches sphve's compiled kernels: a directory keyed by a hash of the kernel sources.

numba checks only the timestamp of the file that defines a cached function, so an edit to an inlined
helper in another module (e.g. the no-slip formula used by the pair kernel) would silently reuse the
old machine code. Keying the cache on every source file that defines numba code avoids that (other
edits do not force a recompile). NUMBA_CACHE_DIR, if set, wins.
"""

import hashlib
import os
from pathlib import Path

_VECTOR_OPTIONS_SET = False


def source_hash(root=None):
    """SHA-256 (first 16 hex digits) of the .py files under ``root`` (default: sphve) that use numba."""
    root = Path(__file__).resolve().parent if root is None else Path(root)
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        text = path.read_bytes()
        if b"njit" in text and path.name != "_kernel_cache.py":
            h.update(str(path.relative_to(root)).encode())
            h.update(text)
    return h.hexdigest()[:16]


def vector_options():
    """Let LLVM's loop vectoriser insert enough runtime alias checks for the pair loops.

    numba cannot mark arrays as non-aliasing, so a loop that reads ~15 arrays and writes one needs
    ~15 run-time overlap checks; LLVM's default limit (8) would leave the pair loops scalar. Set once
    per process, before any kernel is compiled (cached kernels were compiled with it too).
    """
    global _VECTOR_OPTIONS_SET
    if _VECTOR_OPTIONS_SET:  # LLVM refuses an option given twice
        return
    import llvmlite.binding as llvm

    llvm.set_option("", "-runtime-memory-check-threshold=64")
    _VECTOR_OPTIONS_SET = True


def default_dir():
    """The installed kernel cache, <package>/__pycache__/numba-<hash> (jobs/ seeds job caches from it)."""
    return Path(__file__).resolve().parent / "__pycache__" / f"numba-{source_hash()}"


def configure():
    """Point numba's cache at default_dir() unless the user chose a directory (NUMBA_CACHE_DIR)."""
    vector_options()
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    import numba

    numba.config.CACHE_DIR = str(default_dir())
