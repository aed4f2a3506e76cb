"""The scenes, lights and patches shipped inside the package, reachable by name.

They live in ``lightbuffer_viz/data`` (a checkout also has the top-level ``data`` link to it) and are
found through :mod:`importlib.resources`, so an installed wheel works from any directory, as
``pyvista.examples`` does::

    >>> from lightbuffer_viz import examples
    >>> examples.scene_names()            # doctest: +ELLIPSIS
    ('airplane_on_plane', 'lamp_in_room', 'paper_like', 'sphere_on_plane', ...)
    >>> examples.scene_path("paper_like").name
    'paper_like.toml'

Names are the file stems under ``data/scenes`` (the shipped scenes) and ``data/hard`` (the hard cases,
which :func:`scene_names` lists after them). :func:`resolve_scene` is what every command and
:func:`lightbuffer_viz.load_scene` use: an existing file path wins, then a shipped name.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from .errors import SceneError

#: the folders under ``data`` that hold scene files, searched in this order
SCENE_DIRS = ("scenes", "hard")
#: the scene ``make demo``, the GUI and the benchmarks start from
DEFAULT_SCENE = "paper_like"


def data_dir() -> Path:
    """The package's data folder (``lightbuffer_viz/data``), as a file-system path.

    Returns
    -------
    pathlib.Path
        The folder. The package is installed unzipped (``zip-safe = false``), so it is a real directory.

    Raises
    ------
    SceneError
        When the folder is missing (a broken install).
    """
    root = resources.files("lightbuffer_viz") / "data"
    path = Path(str(root))
    if not path.is_dir():  # pragma: no cover - a broken install
        raise SceneError(path, "", "the package's data folder is missing (reinstall lightbuffer_viz)")
    return path


def data_path(*parts: str) -> Path:
    """A file inside the package's data folder, e.g. ``data_path("lights", "paper_disk_16x16_100.txt")``.

    Parameters
    ----------
    *parts : str
        Path components below ``lightbuffer_viz/data``.

    Returns
    -------
    pathlib.Path
        The path (not checked to exist).
    """
    return data_dir().joinpath(*parts)


def scene_names(include_hard: bool = True) -> tuple[str, ...]:
    """The names of the shipped scenes (``data/scenes``), then of the hard cases (``data/hard``).

    Parameters
    ----------
    include_hard : bool, default True
        Also list the hard cases (after the shipped scenes).

    Returns
    -------
    tuple of str
        The file stems, sorted within each folder.
    """
    names = []
    for folder in SCENE_DIRS if include_hard else SCENE_DIRS[:1]:
        names += sorted(p.stem for p in (data_dir() / folder).glob("*.toml"))
    return tuple(names)


def scene_path(name: str) -> Path:
    """The file of the shipped scene called ``name`` (its file stem; ``.toml`` may be given).

    Parameters
    ----------
    name : str
        The scene's name, e.g. ``"paper_like"``.

    Returns
    -------
    pathlib.Path
        The scene file (``data/scenes`` searched before ``data/hard``).

    Raises
    ------
    SceneError
        When no shipped scene has that name; the message lists the names there are.
    """
    stem = name[:-5] if name.endswith(".toml") else name
    for folder in SCENE_DIRS:
        path = data_dir() / folder / f"{stem}.toml"
        if path.is_file():
            return path
    raise SceneError(name, "", "no such scene file, and no shipped scene of that name "
                     f"(shipped: {', '.join(scene_names())})")


def resolve_scene(name_or_path: str | Path) -> Path:
    """A scene file for a path or a shipped scene's name: an existing path wins, then a name.

    A string that looks like a path (has a folder part) and does not exist is returned unchanged, so the
    loader reports it as a missing file, naming it.

    Parameters
    ----------
    name_or_path : str or pathlib.Path
        A scene file, or the name of a shipped scene.

    Returns
    -------
    pathlib.Path
        The file to load.

    Raises
    ------
    SceneError
        When ``name_or_path`` is neither an existing file, nor path-like, nor a shipped scene's name.
    """
    path = Path(name_or_path)
    if path.exists() or len(path.parts) > 1:
        return path
    if path.suffix not in ("", ".toml"):
        return path
    return scene_path(str(name_or_path))
