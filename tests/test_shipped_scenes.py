"""Every shipped scene: light buffer == reference on every (point, luxel) pair, for every B."""

from pathlib import Path

import pytest

import lightbuffer_viz as lb
from lightbuffer_viz.scene.scene import sample_receivers
from tests.test_engine import compare

SCENES = sorted((Path(__file__).resolve().parent.parent / "data" / "scenes").glob("*.toml"))


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_shipped_scene_matches_reference_for_every_light(path):
    scene = lb.load_scene(path)
    pts = sample_receivers(scene, 1200, seed=1)
    for k in range(len(scene.lights)):
        _, _, occ = compare(scene, pts, f"shipped: {path.stem} light {k}", light=k)
        state = lb.occlusion_state(occ)
        # each shipped light casts a visible shadow with a penumbra on these receivers
        assert (state == 0).any() and (state == 1).any() and (state == 2).any()
