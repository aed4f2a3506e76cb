"""Errors that reach users: one clear sentence naming where, what and what is allowed."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import os


class LbvizError(ValueError):
    """Base class of every error lightbuffer_viz raises on purpose."""


class SceneError(LbvizError):
    """Invalid scene description: a file, a field, and what would be allowed.

    Parameters
    ----------
    source : str or os.PathLike
        The file (or ``"<arrays>"`` for data given in Python).
    field : str
        Dotted path of the offending field, e.g. ``"lights[1].luxels"``.
    problem : str
        What is wrong and what is allowed.
    """

    def __init__(self, source: str | os.PathLike, field: str, problem: str) -> None:
        self.source, self.field, self.problem = str(source), str(field), str(problem)
        where = f"{self.source}: {self.field}" if self.field else self.source
        super().__init__(f"{where}: {self.problem}")


class EngineError(LbvizError):
    """A request the engine cannot answer correctly, refused rather than guessed.

    For example arrays that disagree in length, or more memory than the process may use.  Raised with
    one message, like :class:`ValueError`.
    """


class ViewError(LbvizError):
    """A view asked of something it cannot draw.

    For example a field without the arrays it needs, or a plotter of another shape.  Raised with one
    message, like :class:`ValueError`.
    """


class ClusterError(LbvizError):
    """A Dask cluster that cannot be used: a scheduler that does not answer, a bad ``--scheduler``, a lost task.

    Raised with one message, like :class:`ValueError`.
    """
