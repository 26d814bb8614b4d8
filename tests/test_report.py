"""The notebooks' shared tables: readable configs, the two protocols side by side."""
from renaissance import report, tasks


def test_a_config_prints_as_a_short_table_with_readable_variants():
    table = report.config_table(tasks.task_config("halfcheetah", "full"))
    values = table["value"]
    assert values["parent 1"].startswith("power_coefs={bfoot=40, ") and "fthigh=186.7}" in values["parent 1"]
    assert values["ppo.n_steps"] == "2048" and values["trainer"] == "population"
    assert all(len(v) < 200 for v in values)  # no 186.66666666666666, no one-line repr


def test_protocol_tables_show_pending_when_the_published_sweep_has_no_seed():
    ours = {0: {p: {"eval_own": [1.0, 2.0]} for p in ("parent 1", "parent 2")}
            | {a: {"eval_after": [3.0, 4.0]} for a in ("new", "fused", "original 1", "original 2", "naive averaging")}}
    tables = report.protocol_tables("Walker2d", ours, {})
    v = tables["Table V (after retraining)"]
    assert v.loc["fused", "ours (mean ± episode std)"] == "3.50 ± 0.50"
    assert v.loc["fused", "as published (mean ± episode std)"] == "—"
    assert v.loc["fused", "paper"] == "1520.59 ± 232.58"
    assert report.protocol_reading("Walker2d", ours, {}) == "The as-published sweep has no finished seed yet."


def test_an_arm_has_one_colour_in_every_figure_and_the_threshold_is_in_the_legend():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from renaissance.report import arm_colors, plot_bands

    assert arm_colors(["fused"])["fused"] == arm_colors(["new", "naive averaging", "fused"])["fused"]
    assert arm_colors(["original 0s"])["original 0s"] == arm_colors(["original 1"])["original 1"]  # MNIST's parent 1
    mine = arm_colors(["fused", "my arm", "another"])
    assert len({mine["fused"], mine["my arm"], mine["another"]}) == 3
    fig, ax = plt.subplots()
    plot_bands(ax, np.arange(3), {"fused": np.ones((2, 3)), "new": np.zeros((2, 3))}, "y", "x", threshold=0.5)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["fused", "new", "the paper's threshold (0.5)"]
    plt.close(fig)
