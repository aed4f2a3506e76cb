"""``lbviz study --quick``: the files, finite numbers, and conclusions that hold in the data."""

import csv
import math
import re

import pytest

from lightbuffer_viz.cli import main


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    assert main(["study", "--quick", "-o", str(out)]) == 0
    with open(out / "results.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    return out, (out / "report.md").read_text(), rows


def _num(cell):
    try:
        return float(cell)
    except ValueError:
        return None


def test_writes_the_report_the_csv_and_every_figure(study):
    out, report, rows = study
    figures = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", report)
    assert {"time_vs_error.png", "time_vs_B.png", "time_vs_S.png", "images.png", "luxels.png"} <= set(figures)
    for name in figures:
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, name
    assert not list(out.glob(".*")), "a temporary file was left behind"
    # the machine, threads and versions; the paper's minutes beside ours
    assert "Numba threads" in report and "numba " in report and "numpy " in report and "matplotlib " in report
    assert "| 830 |" in report and "| 11.7 |" in report
    parts = {r["part"] for r in rows}
    assert {"grid", "luxels-render", "luxels-points", "peers"} <= parts
    ids = [r["id"] for r in rows]
    assert len(ids) == len(set(ids))
    # every configuration the report lists as having run is in the CSV
    for cid in re.findall(r"`((?:grid|luxels|peers)/[^`]+)`", report):
        assert cid in ids, cid


def test_every_numeric_cell_is_finite(study):
    _, _, rows = study
    assert rows
    n = 0
    for r in rows:
        for key, cell in r.items():
            v = _num(cell)
            if v is not None:
                assert math.isfinite(v), (r["id"], key, cell)
                n += 1
    assert n > 10 * len(rows)
    for r in rows:  # the measured columns are there
        assert _num(r["rms_occlusion_error"]) is not None, r["id"]
        if r["part"] == "grid":
            for key in ("seconds", "exact_evaluations", "candidates_per_point", "de2000_mean", "de2000_p95",
                        "state_differs_share", "max_occlusion_error"):
                assert _num(r[key]) is not None, (r["id"], key)


def test_the_computed_conclusion_holds_in_the_csv(study):
    _, report, rows = study
    found = re.findall(r"The cheapest setting with mean CIEDE2000 < ([\d.]+) for the (\w+) lights is `([^`]+)`",
                       report)
    assert {size for _, size, _ in found} == {"point", "medium", "large"}
    by_id = {r["id"]: r for r in rows}
    for bound, size, cid in found:
        bound = float(bound)
        row = by_id[cid]
        assert row["part"] == "grid" and row["light_size"] == size
        assert float(row["de2000_mean"]) < bound
        ok = [r for r in rows if r["part"] == "grid" and r["light_size"] == size and float(r["de2000_mean"]) < bound]
        assert float(row["seconds"]) == min(float(r["seconds"]) for r in ok)
    # S = 1 is exact at every B: no error anywhere
    for r in rows:
        if r["part"] == "grid" and r["S"] == "1":
            assert float(r["max_occlusion_error"]) == 0 and float(r["de2000_mean"]) == 0, r["id"]
