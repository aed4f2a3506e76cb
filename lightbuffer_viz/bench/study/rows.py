"""What the study measured: one typed row per configuration (:class:`StudyRow`), the CSV's columns, and
what else a run records for the report and the figures (:class:`StudyInfo`, :class:`StudyNotes`).

A row is keyed by its part, light size, method, ``B``, ``S``, ``G`` (and
``N`` for Monte Carlo); its id (``grid/medium/B64/S8``,
``peers/large/montecarlo/N16``, ...) is made from that key, never parsed
back.  :func:`select` and :func:`find` look rows up by key fields.
"""

import dataclasses
from typing import Any, NamedTuple

import numpy as np

from .plans import StudyPlan

#: the columns of ``results.csv``, in order: ``id`` and the :class:`StudyRow` fields written
CSV_COLUMNS = ("id", "part", "light_size", "method", "B", "S", "G", "N", "luxels", "pixels", "points", "runs",
               "seconds", "seconds_min", "seconds_max", "occlusion_s", "cpu_per_wall", "us_per_point",
               "exact_evaluations", "exact_share", "candidates_per_point", "agreement",
               "rms_occlusion_error", "max_occlusion_error", "state_differs_share", "lit_umbra_swaps",
               "de2000_mean", "de2000_p95", "de2000_max", "paper_minutes")

#: the study's parts, as in the ``part`` column
PARTS = ("grid", "luxels-render", "luxels-points", "peers")
#: ``StudyRow.kind``: the method's short name (in peers' ids; ``"mask"`` is the paper's 100-luxel mask light)
KINDS = ("lightbuffer", "bruteforce", "embree", "montecarlo", "mask")


@dataclasses.dataclass
class StudyRow:
    """One configuration of the study and what was measured on it (a row of ``results.csv``).

    The key is ``part``, ``light_size``, ``kind`` (the method), ``B``, ``S``,
    ``G`` and ``N``; ``method`` is the method's name as the CSV writes it.
    Everything else is measured; None where it does not apply (an empty
    CSV cell).
    """

    # the key
    part: str
    light_size: str
    kind: str
    method: str
    B: int | None = None
    S: int | None = None
    G: int | None = None
    N: int | None = None
    # sizes
    luxels: int | None = None
    pixels: int | None = None
    points: int | None = None
    # times
    runs: int | None = None
    seconds: float | None = None
    seconds_min: float | None = None
    seconds_max: float | None = None
    occlusion_s: float | None = None
    cpu_per_wall: float | None = None
    us_per_point: float | None = None
    # work
    exact_evaluations: int | None = None
    exact_share: float | None = None
    candidates_per_point: float | None = None
    # errors
    agreement: float | None = None
    rms_occlusion_error: float | None = None
    max_occlusion_error: float | None = None
    state_differs_share: float | None = None
    lit_umbra_swaps: int | None = None
    de2000_mean: float | None = None
    de2000_p95: float | None = None
    de2000_max: float | None = None
    paper_minutes: float | None = None
    #: a Monte Carlo row whose N was chosen so its time matches the light buffer's (not a CSV column)
    equal_time: bool = False

    def __post_init__(self):
        if self.part not in PARTS or self.kind not in KINDS:
            raise ValueError(f"unknown study row part {self.part!r} or kind {self.kind!r}")

    @property
    def id(self) -> str:
        """The configuration's id in the report and the CSV, made from the key."""
        if self.part == "grid":
            return f"grid/{self.light_size}/B{self.B}/S{self.S}"
        if self.part.startswith("luxels"):
            grid = "mask100" if self.kind == "mask" else f"G{self.G}"
            return f"luxels/{self.part.removeprefix('luxels-')}/{grid}"
        tail = (f"/B{self.B}" if self.kind == "lightbuffer" else "") + (f"/N{self.N}" if self.kind == "montecarlo"
                                                                        else "")
        return f"peers/{self.light_size}/{self.kind}{tail}"

    def matches(self, **key: Any) -> bool:
        """Whether every given field equals its value (``row.matches(part="grid", B=64)``)."""
        return all(getattr(self, k) == v for k, v in key.items())

    def csv_values(self) -> list:
        """The values of :data:`CSV_COLUMNS`, in order (None where a column does not apply)."""
        return [getattr(self, c) for c in CSV_COLUMNS]


def select(rows: list[StudyRow], **key: Any) -> list[StudyRow]:
    """The rows whose fields equal ``key`` (in their order).

    Parameters
    ----------
    rows : list of StudyRow
    **key
        Field names and values, e.g. ``part="peers", light_size="medium"``.

    Returns
    -------
    list of StudyRow
    """
    return [r for r in rows if r.matches(**key)]


def find(rows: list[StudyRow], **key: Any) -> StudyRow | None:
    """The one row whose fields equal ``key``, or None when there is none.

    Parameters
    ----------
    rows : list of StudyRow
    **key
        Field names and values that pick one row.

    Returns
    -------
    StudyRow or None

    Raises
    ------
    ValueError
        When more than one row matches.
    """
    found = select(rows, **key)
    if len(found) > 1:
        raise ValueError(f"{len(found)} study rows match {key}: {[r.id for r in found]}")
    return found[0] if found else None


def values(rows: list[StudyRow], field: str) -> list:
    """The sorted distinct values of ``field`` over ``rows``, None left out."""
    return sorted({getattr(r, field) for r in rows if getattr(r, field) is not None})


@dataclasses.dataclass
class EqualTime:
    """Monte Carlo's N at the light buffer's time: the sweep's times fit ``t = intercept + N x slope``."""

    n: int
    light_buffer_s: float
    intercept: float
    slope: float


@dataclasses.dataclass
class StudyNotes:
    """What the runs noticed on the way, for the report."""

    #: (id, seconds) of the B = 1, S = 1 render that went over ``plan.b1_limit_s``, when one did
    b1_limited: tuple[str, float] | None = None
    #: Embree's first run per light (BVH build + traversal), seconds
    embree_first_run_s: list[float] = dataclasses.field(default_factory=list)
    #: light size -> Monte Carlo at the light buffer's time
    equal_time: dict[str, EqualTime] = dataclasses.field(default_factory=dict)


@dataclasses.dataclass
class StudyInfo:
    """Everything about one study run that is not a row: the plan, the machine, JIT, notes, the scene."""

    plan: StudyPlan
    machine: str
    versions: str
    jit: dict[str, float]
    notes: StudyNotes
    scene: object
    scene_path: str
    n_points: int
    embree: bool
    cpus: int | None
    #: light size -> (sized scene, its exact S = 1 render)
    exacts: dict
    #: the whole run's seconds (set before the report is written)
    seconds: float = float("nan")
    #: 1-minute load average at the start and at the end
    load: tuple[float, float] = (float("nan"), float("nan"))


class KeptImage(NamedTuple):
    """A render kept for the figures: its sRGB image, its CIEDE2000 map against the reference (None for the
    reference itself) and its row."""

    image: np.ndarray
    de2000: np.ndarray | None
    row: StudyRow
