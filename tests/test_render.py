"""Renders show what the numbers say: the picked episode is the evaluation's, and animations survive HTML export."""
import base64
import re

import numpy as np
import pytest

from renaissance.analysis import render
from renaissance.paper import configs
from renaissance.rl.results import results_from_json
from renaissance.rl.taskconfig import kw
from renaissance.sweeps import jobs


def test_modes_split_a_bimodal_evaluation_and_leave_a_unimodal_one_whole():
    bimodal = np.array([905.0, 88, 901, 910, 120, 138, 899, 903, 95, 907])
    low, high = render.modes(bimodal)
    assert sorted(bimodal[low]) == [88, 95, 120, 138] and len(high) == 6
    assert render.modes(np.array([10.0, 12, 11, 13, 9, 14, 12, 11, 10, 13])) is None
    assert render.modes(np.array([0.0, 0, 100, 100, 100])) is not None
    assert render.modes(np.array([0.0, 100, 100, 100, 100])) is None  # one stray episode is not a mode


def test_the_picked_episode_replays_to_its_recorded_return():
    config = configs.section_config("walker2d", "full")
    results = jobs.load_results(config, "full")
    assert results, "the committed Walker2d results are missing"
    picks = render.representative_episodes(results, "fused")
    means = sorted(np.mean(r["fused"].eval_after) for r in results.values())
    assert np.mean(results[picks[0].seed]["fused"].eval_after) == means[(len(means) - 1) // 2]
    for pick in picks[:1]:  # the first is enough to show the replay is exact; a second doubles the time
        assert results[pick.seed]["fused"].eval_after[pick.index] == pick.reward
        model, stats = jobs.load_job_model(config, "full", pick.seed, "fused")
        frames = render.render_episode(model, config.env_id, kw(config.new_kwargs), seed=pick.reset_seed, stats=stats,
                                       every=100, before=pick.before)
        assert frames.reward == pytest.approx(pick.reward, rel=1e-6)


def test_an_animation_is_an_apng_that_html_export_keeps():
    import nbformat
    from nbconvert import HTMLExporter

    rng = np.random.default_rng(0)
    images = [np.full((32, 48, 3), 255, np.uint8) for _ in range(6)]
    for k, im in enumerate(images):
        im[8:16, 4 + 6 * k: 10 + 6 * k] = (200, 30, 30)  # a square moving right
    anim = render.Animation(render.Frames(images, list(range(0, 12, 2)), [np.zeros((0, 2))] * 6), shrink=1)
    png = anim._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and b"acTL" in png  # an animated PNG
    assert "6 frames" in repr(anim)
    nb = nbformat.v4.new_notebook()
    cell = nbformat.v4.new_code_cell("anim")
    cell.outputs = [nbformat.v4.new_output("display_data", data={"image/png": base64.b64encode(png).decode(),
                                                                 "text/plain": repr(anim)})]
    nb.cells.append(cell)
    html, _ = HTMLExporter().from_notebook_node(nb)
    found = re.search(r'src="data:image/png;base64,([A-Za-z0-9+/=\s]+)"', html)
    assert found and b"acTL" in base64.b64decode(found.group(1))
    with pytest.raises(ValueError, match="no frames"):
        render.Animation(render.Frames([], [], []))
    del rng


def test_an_arm_that_both_walks_and_stands_renders_one_episode_of_each():
    from renaissance.rl.protocol import eval_seed_of

    returns = {0: [900.0, 1700.0, 950.0], 1: [1000.0, 880.0, 1600.0]}
    gaits = {0: ["stands", "walks", "stands"], 1: ["stands", "stands", "walks"]}
    results = results_from_json({s: {"fused": {"eval_after": r}} for s, r in returns.items()})
    moves = {s: {"fused": [{"gait": g, "metres": 17.0 if g == "walks" else 0.3} for g in gaits[s]]} for s in gaits}
    walks, stands = render.episodes_by_gait(results, moves)
    assert (walks.seed, walks.index, walks.reward) == (1, 2, 1600.0)  # the lower middle of 1600 and 1700
    assert (stands.seed, stands.index, stands.reward) == (0, 0, 900.0)  # 880, 900, 950, 1000: the lower middle
    assert stands.reset_seed == eval_seed_of(0) + 50 and "walks (17.0 m" in walks.label
    only_standing = {s: {"fused": [dict(e, gait="stands") for e in m["fused"]]} for s, m in moves.items()}
    assert render.episodes_by_gait(results, only_standing) is None
