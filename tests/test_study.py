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


# ----------------------------------------------------------------------------- the pieces, without running the study
def test_row_ids_are_made_from_the_key():
    from lightbuffer_viz.bench.study import StudyRow

    def row(part, kind, **key):
        return StudyRow(part=part, light_size=key.pop("light_size", "medium"), kind=kind, method="m", **key)

    assert row("grid", "lightbuffer", B=64, S=8).id == "grid/medium/B64/S8"
    assert row("luxels-render", "lightbuffer", B=64, S=1, G=16).id == "luxels/render/G16"
    assert row("luxels-points", "mask", B=64).id == "luxels/points/mask100"
    assert row("peers", "bruteforce", light_size="large").id == "peers/large/bruteforce"
    assert row("peers", "lightbuffer", B=128).id == "peers/medium/lightbuffer/B128"
    assert row("peers", "embree", light_size="point").id == "peers/point/embree"
    assert row("peers", "montecarlo", N=16).id == "peers/medium/montecarlo/N16"
    with pytest.raises(ValueError):
        row("grids", "lightbuffer")


def test_csv_columns_are_row_fields_and_cells_are_written_as_before(tmp_path):
    import dataclasses

    from lightbuffer_viz.bench.study import CSV_COLUMNS, StudyRow, find, select, write_csv

    fields = {f.name for f in dataclasses.fields(StudyRow)}
    assert set(CSV_COLUMNS) - {"id"} <= fields
    rows = [StudyRow(part="grid", light_size="medium", kind="lightbuffer", method="light buffer + adaptive", B=64,
                     S=8, runs=1, seconds=0.123456789, cpu_per_wall=float("nan"), lit_umbra_swaps=0,
                     paper_minutes=11.7),
            StudyRow(part="peers", light_size="medium", kind="montecarlo", method="Monte Carlo + Embree, N=4", N=4,
                     equal_time=True)]
    write_csv(tmp_path / "r.csv", rows)
    with open(tmp_path / "r.csv", newline="") as fh:
        back = list(csv.DictReader(fh))
    assert tuple(back[0]) == CSV_COLUMNS
    assert back[0]["id"] == "grid/medium/B64/S8" and back[0]["seconds"] == "0.123457"
    assert back[0]["cpu_per_wall"] == "" and back[0]["lit_umbra_swaps"] == "0" and back[0]["paper_minutes"] == "11.7"
    assert back[1]["N"] == "4" and back[1]["B"] == "" and "equal_time" not in back[1]
    assert find(rows, part="peers", N=4) is rows[1] and find(rows, part="luxels-points") is None
    assert select(rows, light_size="medium") == rows
    with pytest.raises(ValueError):
        find(rows, light_size="medium")


def test_plans_keep_their_names_apart_from_the_render_plan():
    from lightbuffer_viz.bench.study import FULL, QUICK, StudyPlan
    from lightbuffer_viz.plan import Plan

    assert isinstance(FULL, StudyPlan) and isinstance(QUICK, StudyPlan) and StudyPlan is not Plan
    assert QUICK.quick and QUICK.runs_after_warmup == 0 and FULL.runs_after_warmup == FULL.repeats == 3
    assert FULL.figure_b == 64 and StudyPlan(b_values=(1, 16)).figure_b == 16


def test_the_shared_timer_warms_up_then_repeats_and_runs_a_slow_configuration_once():
    from lightbuffer_viz.bench.occlusion import measure, timed

    calls = []

    def run(seconds):
        def one():
            calls.append(seconds)
            return seconds, seconds / 2, len(calls)
        return one

    times, cpu, out = measure(run(0.5), 3)
    assert times == [0.5, 0.5, 0.5] and cpu == 0.5 and out == 4 and len(calls) == 4  # warm-up + 3
    calls.clear()
    assert measure(run(0.5), 3, slow_s=0.1) == ([0.5], 0.5, 1)  # slower than slow_s: the first run alone
    calls.clear()
    assert measure(run(0.5), 0) == ([0.5], 0.5, 1)  # no repeats: the first run alone
    t, c, out = timed(lambda: "x")()
    assert out == "x" and t >= 0 and c >= 0


def test_the_shared_embree_occluder_sees_a_triangle_between_origin_and_target():
    import numpy as np

    from lightbuffer_viz.bench.occlusion import EmbreeOccluder, embree_available, embree_visible

    if not embree_available():
        pytest.skip("embreex not installed")
    tris = np.array([[[-1.0, -1.0, 1.0], [1.0, -1.0, 1.0], [0.0, 1.0, 1.0]]])
    origins = np.zeros((3, 3))
    targets = np.array([[0.0, 0.0, 2.0], [0.0, 0.0, 0.5], [5.0, 5.0, 2.0]])
    assert EmbreeOccluder(tris).occluded(origins, targets).tolist() == [True, False, False]
    vis = embree_visible(tris, origins[:2], targets, threads=2)()
    assert vis.shape == (2, 3) and vis.tolist() == [[False, True, True]] * 2


def test_embree_rays_see_no_luxel_from_behind_the_light_as_the_reference():
    """A ceiling lamp in a closed room: the points on the ceiling, behind the lamp's plane, see none of its
    luxels in the reference; Embree's rays alone would reach them, so the light's side is applied."""
    import numpy as np

    import lightbuffer_viz as lb
    from lightbuffer_viz.bench.occlusion import embree_available, embree_visible
    from lightbuffer_viz.scene.scene import sample_receivers

    if not embree_available():
        pytest.skip("embreex not installed")
    scene = lb.load_scene("lamp_in_room")
    setup = lb.ShadowSetup(scene, 0)
    pts = sample_receivers(scene, 2000, seed=1)
    behind = (pts - setup.light.center) @ setup.light.w <= 0
    assert behind.any() and not behind.all()
    ref = setup.reference_visible(pts)
    lux = setup.light.luxel_positions()
    rays = embree_visible(setup.tris_world, pts, lux)()
    assert rays[behind].any()  # what the rays alone find
    vis = embree_visible(setup.tris_world, pts, lux, threads=2, light=setup.light)()
    assert not vis[behind].any() and np.mean(vis == ref) > 0.999
