"""The stages of a render, by name, and the timer that adds up their seconds.

``RenderResult.timings`` maps these names to seconds, in this order; the
CLI prints them, the GUI prefixes them with ``render:``, and the benchmarks
sum every stage but :data:`STAGE_JIT` (:func:`seconds_after_jit`).
"""

from __future__ import annotations

import contextlib
import time
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Iterator, Mapping, Sequence

STAGE_JIT = "jit warm-up"
STAGE_PLAN = "plan"
STAGE_DEPTH_BUFFER = "depth buffer"
STAGE_LIGHT_BUFFERS = "light buffers"
STAGE_OCCLUSION = "occlusion (adaptive)"
STAGE_SHADING = "shading"
STAGE_SRGB = "sRGB encode"

#: every stage of a render, in the order they are reported
RENDER_STAGES = (STAGE_JIT, STAGE_PLAN, STAGE_DEPTH_BUFFER, STAGE_LIGHT_BUFFERS, STAGE_OCCLUSION, STAGE_SHADING,
                 STAGE_SRGB)


class Stages:
    """Seconds per stage, added up over every ``with stages(name):`` block of that name.

    ``seconds`` holds ``names`` first (at 0.0, so the report keeps that order), then any other
    stage in the order it was first left.  A stage entered inside another is counted in its own
    name only: the outer stage's seconds leave out the inner one's (the plan's stage leaves out
    the light buffers it builds).

    Parameters
    ----------
    names : sequence of str, default ()
        The stages reported first, in this order (e.g. :data:`RENDER_STAGES`).

    Attributes
    ----------
    seconds : dict of str to float
        Seconds per stage name.

    Examples
    --------
    >>> stages = Stages(("a", "b"))
    >>> with stages("a"):
    ...     with stages("b"):
    ...         pass
    >>> list(stages.seconds)
    ['a', 'b']
    """

    def __init__(self, names: Sequence[str] = ()) -> None:
        self.seconds = dict.fromkeys(names, 0.0)
        self._open = []  # per stage entered and not yet left: [start time, seconds of the stages inside it]

    @contextlib.contextmanager
    def __call__(self, name: str) -> Iterator[None]:
        frame = [time.perf_counter(), 0.0]
        self._open.append(frame)
        try:
            yield
        finally:
            self._open.pop()
            took = time.perf_counter() - frame[0]
            self.seconds[name] = self.seconds.get(name, 0.0) + (took - frame[1])
            if self._open:
                self._open[-1][1] += took


def untimed(name: str) -> contextlib.AbstractContextManager[None]:
    """A stand-in for a :class:`Stages` timer that records nothing.

    Parameters
    ----------
    name : str
        The stage's name (ignored).

    Returns
    -------
    contextlib.AbstractContextManager
        A context manager that does nothing.
    """
    return contextlib.nullcontext()


def seconds_after_jit(timings: Mapping[str, float]) -> float:
    """The seconds of every stage in ``timings`` but the JIT warm-up (:data:`STAGE_JIT`).

    Parameters
    ----------
    timings : dict of str to float
        Seconds per stage (``RenderResult.timings``).

    Returns
    -------
    float
        Their sum, without :data:`STAGE_JIT`.
    """
    return sum(v for k, v in timings.items() if k != STAGE_JIT)
