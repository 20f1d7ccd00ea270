"""Files written whole or not at all: one helper for every output of railmodel.

A reader (a resumed sweep, a second process, the user) must never see half a
file: each output is written to a temporary file beside its target and
moved over it with :func:`os.replace` (atomic on POSIX and Windows) once
it is complete and on disk. An interrupted write leaves the target as it
was and no temporary file behind (a killed process leaves
``.NAME.PID.tmp``, which :func:`railmodel.sweep.run_sweep` clears).
"""

import contextlib
import os
from pathlib import Path


@contextlib.contextmanager
def atomic_path(path):
    """A temporary path beside ``path`` to write to; it replaces ``path`` when the block ends without an error.

    Use it for writers that take a path (``Dataset.to_netcdf``) or open it
    themselves. The file is flushed to disk before the replacement.
    """
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_text(path, text):
    """Write ``text`` to ``path`` atomically (:func:`atomic_path`)."""
    with atomic_path(path) as tmp:
        Path(tmp).write_text(text)
