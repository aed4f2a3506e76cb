"""Atomic output: write to temporary files beside the targets, then rename them all.

Nothing half-written is ever left at a target path: an exception (or Ctrl-C)
while writing removes the temporary files and leaves the old targets
untouched, and the files of one result (a render's PNG and its ``.npz``, a
field's ``.vtp`` and its heatmap) are renamed together, with Ctrl-C held
back until the last rename is done.  A process killed outright (SIGKILL)
can leave its hidden temporary files behind; their names carry the
writer's process id, and the next write into that folder removes those
whose process is gone.
"""

from __future__ import annotations

import contextlib
import os
import re
import signal
import tempfile
import threading
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Iterator

    import pyvista
    from numpy.typing import ArrayLike

_TMP = "lbtmp"  # marks our temporary files: .{stem}-lbtmp{pid}-{random}{suffix}


@contextlib.contextmanager
def atomic_paths(*targets: str | os.PathLike) -> Iterator[list[Path]]:
    """Yield one temporary path per target (same folder and suffix); rename each onto its target on success.

    The targets' folders are made if needed.  On an exception the temporary files are removed and the
    targets left untouched; on success all are renamed together, with Ctrl-C held back until the last
    rename is done.

    Parameters
    ----------
    *targets : str or os.PathLike
        The files to write.

    Yields
    ------
    list of pathlib.Path
        One temporary path per target, in order, to write to.
    """
    targets = [Path(t) for t in targets]
    tmps = []
    try:
        for target in targets:
            target.parent.mkdir(parents=True, exist_ok=True)
            _remove_stale(target)
            fd, tmp = tempfile.mkstemp(prefix=f".{target.stem}-{_TMP}{os.getpid()}-", suffix=target.suffix,
                                       dir=target.parent)
            os.close(fd)
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would make outputs private
            tmps.append(Path(tmp))
        yield tmps
        _rename_all(list(zip(tmps, targets)))
    except BaseException:
        for tmp in tmps:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
        raise


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path (same folder and suffix as ``target``); rename onto ``target`` on success.

    Parameters
    ----------
    target : str or os.PathLike
        The file to write.

    Yields
    ------
    pathlib.Path
        The temporary path to write to.
    """
    with atomic_paths(target) as (tmp,):
        yield tmp


def _rename_all(pairs):
    """``os.replace`` every (tmp, target); a Ctrl-C meanwhile is raised after the last one."""
    held = []
    main = threading.current_thread() is threading.main_thread()
    old = signal.signal(signal.SIGINT, lambda *_: held.append(True)) if main else None
    try:
        for tmp, target in pairs:
            os.replace(tmp, target)
    finally:
        if main:
            signal.signal(signal.SIGINT, old)
    if held:
        raise KeyboardInterrupt


def _remove_stale(target):
    """Remove temporary files for ``target`` left by processes that no longer exist."""
    pattern = re.compile(re.escape(f".{target.stem}-{_TMP}") + r"(\d+)-.*" + re.escape(target.suffix) + "$")
    try:
        names = os.listdir(target.parent)
    except OSError:
        return
    for name in names:
        m = pattern.match(name)
        if m is None or int(m.group(1)) == os.getpid() or _alive(int(m.group(1))):
            continue
        with contextlib.suppress(OSError):
            os.unlink(target.parent / name)


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def write_npz(path: str | os.PathLike, **arrays: ArrayLike) -> None:
    """Write ``arrays`` to ``path`` as a compressed ``.npz`` (not atomic: see :func:`save_npz`).

    Parameters
    ----------
    path : str or os.PathLike
        The file to write.
    **arrays : array_like
        The arrays, by name.
    """
    import numpy as np

    with open(path, "wb") as fh:
        np.savez_compressed(fh, **arrays)


def save_polydata(mesh: pyvista.DataSet, path: str | os.PathLike) -> None:
    """Write a PyVista dataset atomically (format from the suffix, e.g. ``.vtp``).

    Parameters
    ----------
    mesh : pyvista.DataSet
        The dataset.
    path : str or os.PathLike
        The file to write.
    """
    with atomic_path(path) as tmp:
        mesh.save(tmp)


def save_npz(path: str | os.PathLike, **arrays: ArrayLike) -> None:
    """:func:`write_npz`, atomically.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write.
    **arrays : array_like
        The arrays, by name.
    """
    with atomic_path(path) as tmp:
        write_npz(tmp, **arrays)
