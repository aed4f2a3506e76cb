"""Errors that reach users: one clear sentence naming where, what and what is allowed."""


class LbvizError(ValueError):
    """Base class of every error lightbuffer_viz raises on purpose."""


class SceneError(LbvizError):
    """Invalid scene description: a file, a field, and what would be allowed.

    Parameters
    ----------
    source : str
        The file (or ``"<arrays>"`` for data given in Python).
    field : str
        Dotted path of the offending field, e.g. ``"lights[1].luxels"``.
    problem : str
        What is wrong and what is allowed.
    """

    def __init__(self, source, field, problem):
        self.source, self.field, self.problem = str(source), str(field), str(problem)
        where = f"{self.source}: {self.field}" if self.field else self.source
        super().__init__(f"{where}: {self.problem}")


class EngineError(LbvizError):
    """A request the engine cannot answer correctly, refused rather than guessed (arrays that disagree
    in length, more memory than the process may use)."""


class ViewError(LbvizError):
    """A view asked of something it cannot draw (a field without the arrays it needs, a plotter of
    another shape)."""
