"""The notebooks' shared tables and plots: readable configs, one colour per arm."""
from renaissance.analysis import report
from renaissance.paper import configs


def test_a_config_prints_as_a_short_table_with_readable_variants():
    table = report.config_table(configs.section_config("halfcheetah", "full"))
    values = table["value"]
    assert values["parent 1"].startswith("power_coefs={bfoot=40, ") and "fthigh=186.7}" in values["parent 1"]
    assert values["ppo.n_steps"] == "2048" and values["trainer"] == "population"
    assert all(len(v) < 200 for v in values)  # no 186.66666666666666, no one-line repr


def test_an_arm_has_one_colour_in_every_figure_and_the_threshold_is_in_the_legend():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from renaissance.analysis.plots import arm_colors, plot_bands

    assert arm_colors(["fused"])["fused"] == arm_colors(["new", "naive averaging", "fused"])["fused"]
    assert arm_colors(["original 0s"])["original 0s"] == arm_colors(["original 1"])["original 1"]  # MNIST's parent 1
    mine = arm_colors(["fused", "my arm", "another"])
    assert len({mine["fused"], mine["my arm"], mine["another"]}) == 3
    fig, ax = plt.subplots()
    plot_bands(ax, np.arange(3), {"fused": np.ones((2, 3)), "new": np.zeros((2, 3))}, "y", "x", threshold=0.5)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["fused", "new", "the paper's threshold (0.5)"]
    plt.close(fig)


def test_a_task_with_no_paper_and_one_seed_reads_as_such():
    from renaissance.analysis import claim_tables, report

    table = {"fused": {"mean": 1.0, "episode_std": 0.5, "seed_std": float("nan"), "n_seeds": 1}}
    one = report.reward_table(table, {}, [("fused", "—")])
    assert list(one.columns) == ["ours (mean ± episode std)", "ours: std across seeds", "ours: seeds"]
    assert one.loc["fused", "ours: std across seeds"] == "— (one seed)"
    with_paper = report.reward_table(table | {"new": {**table["fused"], "n_seeds": 3, "seed_std": 0.25}},
                                     {"fused": (2.0, 0.1)}, [("fused", "fused"), ("new", "new")])
    assert with_paper.loc["fused", "paper"] == "2.00 ± 0.10" and with_paper.loc["new", "paper"] == "—"
    assert with_paper.loc["new", "ours: std across seeds"] == "0.25"
    assert "paper" not in claim_tables.legend(paper=False) and "the paper's own margin" in claim_tables.legend()
