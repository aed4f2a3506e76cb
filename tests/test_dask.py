"""Dask: lazy arrays in and out, the cluster path of ShadowSetup.rows, fields and renders on a real LocalCluster.

One LocalCluster of two worker processes serves the whole module (started once, its workers warmed from
Numba's cache).  Every result is compared bit for bit with the local (threaded) call.
"""

import math
import pickle
import threading
import time

import dask
import dask.array as da
import numpy as np
import pytest
from distributed import Client, LocalCluster

import lightbuffer_viz as lb
from lightbuffer_viz import cluster, config
from lightbuffer_viz.api import ShadowSetup
from lightbuffer_viz.errors import ClusterError, SceneError
from lightbuffer_viz.scene.scene import sample_receivers


@pytest.fixture(scope="module")
def client():
    # Dask's active memory manager drops replicas no task waits for every 2 s (ReduceReplicas): on a loaded machine
    # it could undo the broadcast scatter that test_rows_under_a_scheduler_... checks, between the runs
    with dask.config.set({"distributed.scheduler.active-memory-manager.start": False}), \
            LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None) as lc, \
            Client(lc) as c:
        c.run(cluster.warm_worker)
        yield c


@pytest.fixture(scope="module")
def scene():
    return lb.load_scene("sphere_on_plane")


@pytest.fixture(scope="module")
def points(scene):
    return sample_receivers(scene, 6000, seed=3)


def test_point_chunks_cover_every_point_once():
    for n, size in [(0, 5), (1, 5), (5, 5), (11, 5), (40000, None)]:
        chunks = cluster.point_chunks(n, size)
        assert sum(chunks) == n
        assert all(0 < c <= (size or config.POINT_CHUNK) for c in chunks)
        ranges = cluster.chunk_ranges(chunks)
        assert [r[0] for r in ranges[1:]] == [r[1] for r in ranges[:-1]]  # contiguous
        assert (ranges[0][0] if ranges else 0) == 0


def test_cluster_tasks_are_big_but_every_worker_gets_several():
    """The cluster's chunk: POINT_CHUNK at least, CLUSTER_CHUNK at most, else CLUSTER_TASKS_PER_WORKER tasks
    per worker."""
    lo, hi, k = config.POINT_CHUNK, config.CLUSTER_CHUNK, config.CLUSTER_TASKS_PER_WORKER
    assert cluster.cluster_chunk(10, 2) == lo  # few points: the local chunk (one task)
    assert cluster.cluster_chunk(10**9, 2) == hi  # a huge field: the largest task
    n = 2 * k * (lo + hi) // 2
    size = cluster.cluster_chunk(n, 2)
    assert lo < size < hi and len(cluster.point_chunks(n, size)) == 2 * k
    assert cluster.cluster_chunk(n, 0) == cluster.cluster_chunk(n, 1)


def test_local_path_reports_progress_in_the_shared_chunks(scene, points):
    setup = ShadowSetup(scene)
    seen = []
    pts = np.concatenate([points] * 4)  # 24,000 points: two chunks of POINT_CHUNK
    setup.rows(pts, seen.append)
    assert tuple(seen) == cluster.point_chunks(len(pts))


@pytest.mark.parametrize("method", ["clusters", "lightbuffer"])
def test_lazy_occlusion_on_the_cluster_is_bit_identical(client, scene, points, method):
    x = da.from_array(points, chunks=((1000, 2500, 2500),  (3,)))
    lazy = lb.occlusion(scene, x, method=method)
    assert isinstance(lazy, da.Array)
    assert lazy.chunks == (x.chunks[0],)
    got = client.compute(lazy).result()
    want = lb.occlusion(scene, points, method=method)
    assert got.dtype == np.float64
    assert np.array_equal(got, want)
    assert 0 < np.count_nonzero((want > 0) & (want < 1))  # the sample crosses the penumbra


def test_lazy_visible_luxels_on_the_cluster_is_bit_identical(client, scene, points):
    x = da.from_array(points[:3000], chunks=(700, 3))
    lazy = lb.visible_luxels(scene, x)
    assert lazy.chunks == (x.chunks[0], (scene.lights[0].n_luxels,))
    assert np.array_equal(client.compute(lazy).result(), lb.visible_luxels(scene, points[:3000]))


def test_the_setup_is_one_node_of_the_graph_not_one_copy_per_task(scene, points):
    x = da.from_array(np.concatenate([points] * 5), chunks=(500, 3))  # 60 blocks
    lazy = lb.occlusion(scene, x)
    graph = dict(lazy.__dask_graph__())
    setup_keys = [k for k, v in graph.items() if "lightbuffer-setup" in str(k)]
    assert len(setup_keys) == 1
    setup_bytes = len(pickle.dumps(ShadowSetup(scene)))
    graph_bytes = len(pickle.dumps(lazy.__dask_graph__()))
    # the points (60 blocks) + one setup: far below 60 setups
    assert graph_bytes < setup_bytes + 2 * x.nbytes
    assert len(x.chunks[0]) * setup_bytes > 10 * graph_bytes


def test_lazy_points_are_validated(scene, points):
    with pytest.raises(SceneError, match="points.*dask array"):
        lb.occlusion(scene, da.zeros((10, 2), chunks=5))
    bad = points[:100].copy()
    bad[7, 1] = np.nan
    with pytest.raises(SceneError, match="points"):
        lb.occlusion(scene, da.from_array(bad, chunks=(50, 3))).compute(scheduler="sync")


def test_rows_under_a_scheduler_match_the_local_rows_and_send_the_setup_once(client, scene, points):
    setup = ShadowSetup(scene)
    want_rows, want_stats = setup.rows(points)
    got = []
    with cluster.scheduler(client, warm=False) as session:
        rows, stats = setup.rows(points, got.append)
        again = setup.occlusion(points[:2000])
        assert len(session._scattered) == 1  # one light, scattered once for both calls
        key = next(iter(session._scattered.values()))[1].key
        held = client.run(lambda dask_worker: key in dask_worker.data)
        assert all(held.values()) and len(held) == 2  # on every worker
    assert np.array_equal(rows, want_rows) and rows.dtype == want_rows.dtype
    assert np.array_equal(stats, want_stats) and stats.dtype == want_stats.dtype
    assert np.array_equal(again, setup.occlusion(points[:2000]))
    tasks = cluster.point_chunks(len(points), cluster.cluster_chunk(len(points), 2))
    assert sum(got) == len(points) and tuple(sorted(got)) == tuple(sorted(tasks))
    assert cluster.current() is None


class _Unpicklable:
    def __init__(self):
        self.lock = threading.Lock()


def test_a_scene_that_cannot_be_sent_gets_one_message(client, scene, points):
    odd = lb.load_scene("sphere_on_plane")
    odd.meshes[0].note = _Unpicklable()
    with pytest.raises(SceneError, match="cannot be sent to Dask workers.*lock"):
        lb.occlusion(odd, da.from_array(points, chunks=(3000, 3)))
    with cluster.scheduler(client, warm=False):
        with pytest.raises(SceneError, match="sphere_on_plane.toml: scene: cannot be sent to Dask workers"):
            ShadowSetup(odd).occlusion(points[:10])


def test_an_unreachable_scheduler_gets_one_message(monkeypatch):
    monkeypatch.setattr(config, "SCHEDULER_TIMEOUT_S", 1)
    with pytest.raises(ClusterError, match="tcp://127.0.0.1:1.*no Dask scheduler answered"):
        with cluster.scheduler("tcp://127.0.0.1:1"):
            pass


@pytest.mark.parametrize("spec", ["local:0", "local:x", "local", ""])
def test_bad_local_specs_are_refused(spec):
    with pytest.raises(ClusterError, match="scheduler"):
        cluster.parse_scheduler(spec)


def test_local_spec_and_address_are_parsed():
    assert cluster.parse_scheduler("local:3") == ("local", 3)
    assert cluster.parse_scheduler("tcp://10.0.0.1:8786") == ("address", "tcp://10.0.0.1:8786")


# ------------------------------------------------------------------ fields, renders, faults (--scheduler)
def _timing(name):
    return name.endswith("_s")  # seconds measured: differ between any two runs


def test_field_with_scheduler_writes_the_same_vtp(client, tmp_path):
    import pyvista as pv

    from lightbuffer_viz.cli import main

    args = ["field", "sphere_on_plane", "--max-edge", "0.5", "--no-png"]
    assert main(args + ["-o", str(tmp_path / "local.vtp")]) == 0
    assert main(args + ["-o", str(tmp_path / "dask.vtp"), "--scheduler", client.scheduler.address]) == 0
    a, b = pv.read(tmp_path / "local.vtp"), pv.read(tmp_path / "dask.vtp")
    assert a.n_points > 1000 and int(a.field_data["refine_passes"][0]) > 0  # refined: several rounds of tasks
    assert np.array_equal(a.points, b.points) and np.array_equal(a.faces, b.faces)
    for data_a, data_b in [(a.point_data, b.point_data), (a.cell_data, b.cell_data), (a.field_data, b.field_data)]:
        assert sorted(data_a.keys()) == sorted(data_b.keys())
        for name in data_a.keys():
            if not _timing(name):
                assert np.array_equal(np.asarray(data_a[name]), np.asarray(data_b[name])), name


def test_render_with_scheduler_writes_the_same_png_and_npz(client, tmp_path):
    from lightbuffer_viz.cli import main

    args = ["render", "sphere_on_plane", "--sampling", "4"]
    assert main(args + ["-o", str(tmp_path / "local.png")]) == 0
    assert main(args + ["-o", str(tmp_path / "dask.png"), "--scheduler", client.scheduler.address]) == 0
    assert (tmp_path / "local.png").read_bytes() == (tmp_path / "dask.png").read_bytes()
    a, b = np.load(tmp_path / "local.npz"), np.load(tmp_path / "dask.npz")
    assert sorted(a.files) == sorted(b.files)
    for name in a.files:
        assert np.array_equal(a[name], b[name]), name
    assert 0 < np.count_nonzero(a["passes_0"]) < a["passes_0"].size  # exact and interpolated pixels both


def test_render_bands_on_the_cluster_keep_the_local_evaluations(client, scene):
    from lightbuffer_viz.render import RenderSettings, render, row_bands

    settings = RenderSettings(sampling=8)
    local = render(scene, settings, band_rows=64)
    assert len(row_bands(local.image.shape[0], 8, 64)) > 4
    with cluster.scheduler(client, warm=False):
        remote = render(scene, settings, band_rows=64)
    assert remote.evaluations == local.evaluations and remote.counters == local.counters
    assert np.array_equal(remote.occlusion, local.occlusion) and np.array_equal(remote.passes, local.passes)


def test_orbit_centres_turn_evenly_about_the_aim_vertical(scene):
    from lightbuffer_viz.scene.variants import aim_point
    from lightbuffer_viz.sweep import orbit_centers

    light = scene.lights[0]
    c = orbit_centers(light, 6)
    aim = aim_point(light)
    assert np.allclose(c[0], light.center) and np.allclose(c[:, 2], light.center[2])
    r = np.hypot(*(c[:, :2] - aim[:2]).T)
    assert np.allclose(r, r[0])
    ang = np.unwrap(np.arctan2(c[:, 1] - aim[1], c[:, 0] - aim[0]))
    assert np.allclose(np.diff(ang), np.radians(60))
    half = orbit_centers(light, 3, 90.0)  # not a full turn: first and last 90 degrees apart
    assert np.isclose(np.dot(half[0, :2] - aim[:2], half[-1, :2] - aim[:2]), 0.0, atol=1e-9 * r[0] ** 2)


def test_a_bad_path_file_is_one_message(tmp_path):
    from lightbuffer_viz.sweep import path_centers

    bad = tmp_path / "path.csv"
    bad.write_text("1, 2\n3, 4\n")
    with pytest.raises(SceneError, match="path.csv: path: needs K >= 1 rows of three"):
        path_centers(bad)
    with pytest.raises(SceneError, match="missing.npy: path: cannot be read"):
        path_centers(tmp_path / "missing.npy")


def test_sweep_steps_match_brute_force_and_the_mean_is_their_mean(scene):
    from lightbuffer_viz.scene.variants import scene_with_lights
    from lightbuffer_viz.sweep import orbit_centers, sweep_field, sweep_lights

    centers = orbit_centers(scene.lights[0], 3)
    field, swept = sweep_field(scene, centers, max_edge=0.6)
    occ = np.stack([np.asarray(field.point_data[f"occlusion_{k}"]) for k in range(3)])
    assert np.array_equal(np.asarray(field.point_data["mean_occlusion"]), occ.mean(axis=0))
    assert np.array_equal(np.asarray(field.field_data["sweep_centers"]), centers)
    assert not np.array_equal(occ[0], occ[1])  # the shadow moved
    flat = np.flatnonzero(np.asarray(field.point_data["curved"]) == 0)
    pick = np.random.default_rng(0).choice(flat, 300, replace=False)
    q = np.asarray(field.point_data["query_points"])[pick]
    for k, light in enumerate(sweep_lights(scene.lights[0], centers)):
        ref = lb.occlusion(scene_with_lights(scene, [light]), q, method="reference")
        assert np.abs(occ[k][pick] - ref).max() <= 2.0 / light.n_luxels  # ties only
        assert np.mean(occ[k][pick] != ref) < 0.02


def test_a_size_sweep_scales_the_light_in_place_and_matches_brute_force(scene, tmp_path):
    """--sizes: the light where it is at each factor; step k is the field of the light scaled by factor k
    (brute force), the factor-1 step is the scene's own light, and a larger light casts a wider penumbra."""
    from lightbuffer_viz.cli import main
    from lightbuffer_viz.scene.variants import scaled_light, scene_with_lights
    from lightbuffer_viz.sweep import size_steps, sweep_field

    centers, scales = size_steps(scene.lights[0], "0.5,1,2")
    np.testing.assert_array_equal(scales, [0.5, 1.0, 2.0])
    field, _ = sweep_field(scene, centers, max_edge=0.6, scales=scales)
    np.testing.assert_array_equal(np.asarray(field.field_data["sweep_scales"]), scales)
    occ = np.stack([np.asarray(field.point_data[f"occlusion_{k}"]) for k in range(3)])
    flat = np.flatnonzero(np.asarray(field.point_data["curved"]) == 0)
    pick = np.random.default_rng(1).choice(flat, 300, replace=False)
    q = np.asarray(field.point_data["query_points"])[pick]
    for k, f in enumerate(scales):
        light = scaled_light(scene.lights[0], f)
        ref = lb.occlusion(scene_with_lights(scene, [light]), q, method="reference")
        assert np.abs(occ[k][pick] - ref).max() <= 2.0 / light.n_luxels  # ties only
    np.testing.assert_array_equal(occ[1][pick], lb.occlusion(scene, q))  # factor 1: the light as given
    penumbra = [(np.asarray(field.point_data[f"state_{k}"]) == 1).sum() for k in range(3)]
    assert penumbra[0] < penumbra[1] < penumbra[2]
    for bad in ("0,1", "a,b", ""):
        with pytest.raises(SceneError, match="--sizes"):
            size_steps(scene.lights[0], bad)
    assert main(["sweep", "sphere_on_plane", "--sizes", "1,3", "--max-edge", "0.8", "--no-png",
                 "-o", str(tmp_path)]) == 0


def test_sweep_with_scheduler_writes_the_same_vtp(client, tmp_path):
    import pyvista as pv

    from lightbuffer_viz.cli import main

    args = ["sweep", "sphere_on_plane", "--orbit", "3", "--max-edge", "0.6", "--no-png"]
    assert main(args + ["-o", str(tmp_path / "local")]) == 0
    assert main(args + ["-o", str(tmp_path / "dask"), "--scheduler", client.scheduler.address]) == 0
    a, b = pv.read(tmp_path / "local" / "sweep.vtp"), pv.read(tmp_path / "dask" / "sweep.vtp")
    assert {"occlusion_0", "occlusion_2", "mean_occlusion"} <= set(a.point_data.keys())
    assert sorted(a.point_data.keys()) == sorted(b.point_data.keys())
    for name in a.point_data.keys():
        assert np.array_equal(np.asarray(a.point_data[name]), np.asarray(b.point_data[name])), name


def test_a_worker_killed_during_a_run_changes_nothing(client, scene, points, monkeypatch):
    import os
    import signal

    setup = ShadowSetup(scene)
    pts = np.concatenate([points] * 3)
    want = setup.rows(pts)
    monkeypatch.setattr(config, "POINT_CHUNK", 300)  # 60 tasks: many in flight when the worker dies
    monkeypatch.setattr(config, "CLUSTER_CHUNK", 300)
    before = client.run(os.getpid)
    address, victim = next(iter(before.items()))
    killed = []

    def progress(k):
        if not killed:  # the first chunk is back, the others are queued or running on both workers
            os.kill(victim, signal.SIGKILL)
            killed.append(victim)

    with cluster.scheduler(client, warm=False):
        got = setup.rows(pts, progress)
    assert killed
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
    # the scheduler drops the dead worker and its nanny starts a new one (for the tests after this one)
    deadline = time.monotonic() + 60
    while address in client.scheduler_info()["workers"] and time.monotonic() < deadline:
        time.sleep(0.2)
    assert address not in client.scheduler_info()["workers"]
    client.wait_for_workers(2, timeout=60)
    assert victim not in client.run(os.getpid).values()
    client.run(cluster.warm_worker)


def test_the_distributed_model_picks_the_fewest_machines_within_the_minute():
    from lightbuffer_viz.bench.distributed import DistributedBench

    b = DistributedBench("s", 1000, 16384, 5e5, {1: 2e5, 2: 3e5}, task_overhead=0.004, scatter=0.5)
    assert b.model_seconds(3e5, 1) == pytest.approx(1.0 + 19 * 0.004 + 0.5)  # ceil(3e5 / 16384) = 19 tasks
    for p in (1e6, 1e8, 8.76e8, 5e9):
        m, c = b.machines_for(p)
        assert c >= b.chunk and math.ceil(p / c) * b.task_overhead <= 6.0 + 1e-9  # a tenth of the minute at most
        assert b.model_seconds(p, m, c) <= 60.0
        assert m == 1 or b.model_seconds(p, m - 1, c) > 60.0


def test_lazy_occlusion_inside_a_scheduler_block_uses_the_scattered_light(client, scene, points):
    x = da.from_array(points, chunks=(1500, 3))
    with cluster.scheduler(client, warm=False) as session:
        lazy = lb.occlusion(scene, x)
        assert len(session._scattered) == 1
        got = client.compute(lazy).result()
    assert np.array_equal(got, lb.occlusion(scene, points))
