"""``lbviz study``: what accuracy costs in time -- the paper's Figure 13, reproduced and extended.

Fossum & Fussell (1987, Fig. 13) measured time against light size, sampling
density ``S`` and light-buffer granularity ``B``, but not error.  This study
measures both, in one process, on the paper-like scene:

* **grid** -- light size (point / medium / large) x ``S`` x ``B`` renders;
  errors against the ``S = 1`` render of the same lights (exact at every
  pixel; identical for every ``B``).
* **luxels** -- luxel grids ``G x G`` (medium lights, ``S = 1``, ``B = 64``)
  against ``G = 64``: what discretising the light costs, on the images and on
  the receiver points.
* **peers** -- on receiver points (:func:`..occlusion.sample_receivers`), the
  light buffer against brute force, Embree occlusion rays to the same luxels,
  and Monte Carlo with Embree (``N`` random points on the light per receiver
  point), with ``N`` also chosen so its time matches the light buffer's.

Times are medians of repeated runs after a warm-up run (a configuration whose
first run is slower than ``slow_s`` is run once); JIT compilation is done
first and reported apart.  Every number in ``report.md``, ``results.csv`` and
the figures is measured in the same run, and the report's conclusions are
computed from those numbers.

Where things live:

* :mod:`.plans` -- what is measured: :class:`StudyPlan`, :data:`FULL`,
  :data:`QUICK`, the light sizes, the paper's minutes, the error bounds;
* :mod:`.rows` -- what was measured: :class:`StudyRow` (one per
  configuration), :data:`CSV_COLUMNS`, :class:`StudyInfo`;
* :mod:`.runs` -- the runs: :func:`run_grid`, :func:`run_luxels`,
  :func:`run_peers` and :func:`run_study`;
* :mod:`.figures` -- one function per figure, :func:`write_figures`;
* :mod:`.report` -- ``results.csv``, the conclusions and ``report.md``, one
  function per section.
"""

from .figures import write_figures
from .plans import DE_BOUND, FULL, LIGHT_SIZES, PAPER_MINUTES, QUICK, RMS_BOUND, StudyPlan, size_label, sized_scene
from .report import compute_conclusions, format_report, write_csv
from .rows import CSV_COLUMNS, StudyInfo, StudyNotes, StudyRow, find, select
from .runs import run_grid, run_luxels, run_peers, run_study

__all__ = ["CSV_COLUMNS", "DE_BOUND", "FULL", "LIGHT_SIZES", "PAPER_MINUTES", "QUICK", "RMS_BOUND", "StudyInfo",
           "StudyNotes", "StudyPlan", "StudyRow", "compute_conclusions", "find", "format_report", "run_grid",
           "run_luxels", "run_peers", "run_study", "select", "size_label", "sized_scene", "write_csv",
           "write_figures"]
