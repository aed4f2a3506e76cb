"""Shared tally of the exactness tests (printed at the end of the run by conftest)."""

ROWS = {}


def record(name, compared, disagree, ties):
    c, d, t = ROWS.get(name, (0, 0, 0))
    ROWS[name] = (c + compared, d + disagree, t + ties)
