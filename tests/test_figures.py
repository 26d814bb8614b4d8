"""The method figures draw what fusion computes: the coupling they show is the one fusion uses."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

from renaissance.fusion.transport import align_layers  # noqa: E402
from renaissance.paper import figures  # noqa: E402
from renaissance.rl.results import results_from_json  # noqa: E402


def test_fig2_of_a_permuted_copy_couples_each_neuron_with_its_twin():
    g = torch.Generator().manual_seed(0)
    w, b = torch.randn(16, 5, generator=g, dtype=torch.float64), torch.randn(16, generator=g, dtype=torch.float64)
    perm = torch.randperm(16, generator=g)
    fig, axes = plt.subplots(1, 2)
    info = figures.plot_ot_technique(axes[0], (w, b), (w[perm], b[perm]))
    figures.plot_coupling(axes[1], (w, b), (w[perm], b[perm]))
    plt.close(fig)
    match = info["coupling"].argmax(axis=1)
    assert np.array_equal(perm[match].numpy(), np.arange(16))  # neuron i of the copy is neuron perm[i]
    assert info["matched distance"] < 1e-12 < info["index-paired distance"]
    aligned, maps = align_layers([(w[perm], b[perm]), (torch.eye(16, dtype=torch.float64), None)],
                                 [(w, b), (torch.eye(16, dtype=torch.float64), None)])
    assert np.allclose(maps[0].numpy(), 16 * info["coupling"])  # the figure's coupling is fusion's


def test_projection_keeps_the_sets_apart_and_centred():
    a, b = np.random.default_rng(0).normal(size=(10, 4)), np.random.default_rng(1).normal(size=(8, 4)) + 3
    pa, pb = figures.project_2d(a, b)
    assert pa.shape == (10, 2) and pb.shape == (8, 2)
    assert np.allclose(np.concatenate([pa, pb]).mean(axis=0), 0)


def test_matching_distances_of_a_permuted_copy_are_zero_and_the_coupling_panel_keeps_the_order():
    g = torch.Generator().manual_seed(1)
    w, b = torch.randn(12, 4, generator=g, dtype=torch.float64), torch.randn(12, generator=g, dtype=torch.float64)
    perm = torch.randperm(12, generator=g)
    third = (torch.randn(12, 4, generator=g, dtype=torch.float64), torch.randn(12, generator=g, dtype=torch.float64))
    d = figures.matching_distances((w, b), (w[perm], b[perm]), third)
    assert list(d) == ["matched", "index-paired", "matched, third network"]
    assert np.allclose(d["matched"], 0) and d["index-paired"].mean() > 0 and d["matched, third network"].min() > 0
    fig, ax = plt.subplots()
    figures.plot_coupling(ax, (w, b), (w[perm], b[perm]))
    xs, ys = ax.collections[0].get_offsets().T  # the coupling's dots, where the permutation puts them
    plt.close(fig)
    assert np.array_equal(perm[xs.astype(int)].numpy(), ys.astype(int))


def test_the_median_seed_is_the_middle_fused_return():
    results = results_from_json({s: {"fused": {"eval_after": [r]}} for s, r in zip(range(5), (3.0, 9.0, 1.0, 5.0, 7.0))})
    assert figures.median_seed(results) == 3  # returns 1, 3, 5, 7, 9: seed 3 holds 5
    assert figures.median_seed(results_from_json({0: {"fused": {"eval_after": [2.0]}}, 1: {"fused": {"eval_after": [1.0]}}})) == 1
