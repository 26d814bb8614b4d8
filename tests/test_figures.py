"""The method figures draw what fusion computes: the coupling they show is the one fusion uses."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

from renaissance import figures  # noqa: E402
from renaissance.fusion import align_layers  # noqa: E402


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
