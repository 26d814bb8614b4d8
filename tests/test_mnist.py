"""MNIST loader, task construction and protocol determinism."""
import dataclasses

import numpy as np
import pytest
import torch

from renaissance.fusion.transport import fuse
from renaissance.paper import mnist, mnist_data


@pytest.fixture(scope="module")
def data():
    return mnist_data.load_mnist()


def test_loader_shapes_dtypes_and_canonical_counts(data):
    assert data["x_train"].shape == (60000, 28, 28) and data["x_train"].dtype == np.uint8
    assert data["x_test"].shape == (10000, 28, 28) and data["x_test"].dtype == np.uint8
    assert data["y_train"].shape == (60000,) and data["y_test"].shape == (10000,)
    assert np.bincount(data["y_test"]).tolist()[:3] == [980, 1135, 1032]
    assert np.bincount(data["y_train"]).tolist()[:2] == [5923, 6742]
    assert data["x_train"].max() == 255


def test_loader_rejects_tampered_file(data, tmp_path):
    bad = dict(data)
    bad["y_test"] = data["y_test"].copy()
    bad["y_test"][0] ^= 1
    np.savez(tmp_path / "mnist.npz", **bad)
    with pytest.raises(ValueError, match="not the pinned MNIST"):
        mnist_data.load_mnist(tmp_path / "mnist.npz")


def test_loader_missing_file_says_how_to_make_it(tmp_path):
    with pytest.raises(FileNotFoundError, match="make data"):
        mnist_data.load_mnist(tmp_path / "absent.npz")


@pytest.mark.parametrize("digits", [(0,), (1,), (0, 1)])
def test_undersampling_leaves_two_no_per_yes(data, digits):
    task = mnist_data.make_task(data, digits, no_per_yes=2.0, val_fraction=0.1, seed=0)
    y = torch.cat([task.y_train, task.y_val])
    n_yes = int((y == mnist_data.YES).sum())
    assert n_yes == int(np.isin(data["y_train"], digits).sum())  # every "yes" kept
    assert int((y == mnist_data.NO).sum()) == 2 * n_yes
    assert abs(len(task.y_val) / len(y) - 0.1) < 1e-3
    assert task.x_train.dtype == torch.float32 and task.x_train.shape[1] == 784
    assert 0.0 <= float(task.x_train.min()) and float(task.x_train.max()) <= 1.0
    assert len(task.y_test) == 10000  # test set is never undersampled


def test_binary_labels_rejects_bad_digits():
    with pytest.raises(ValueError, match="digits 0-9"):
        mnist_data.binary_labels(np.arange(10), (10,))


def test_scale_configs():
    assert mnist.MnistConfig.at_scale("full") == mnist.MnistConfig()
    with pytest.raises(ValueError, match="unknown scale"):
        mnist.MnistConfig.at_scale("huge")
    assert mnist.MnistConfig().key() == dataclasses.replace(mnist.MnistConfig(), seeds=(9,)).key()


def test_same_seed_gives_same_fused_weights_and_curves(data, tmp_path, monkeypatch):
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    cfg = mnist.MnistConfig(epochs=1, train_fraction=0.05, seeds=(3,))
    first = mnist.train_or_read_seed(cfg, 3, "test", data)
    second = mnist.train_or_read_seed(cfg, 3, "test", data, force=True)
    for arm in mnist.ARMS:
        assert first.arms[arm]["curves"] == second.arms[arm]["curves"]
    fused = [fuse(mnist.load_parents(cfg, 3, "test"), method="ot") for _ in range(2)]
    for p, q in zip(fused[0].parameters(), fused[1].parameters()):
        assert torch.equal(p, q)
    # a cached seed is read back, not recomputed
    assert mnist.train_or_read_seed(cfg, 3, "test", data).seconds == second.seconds
