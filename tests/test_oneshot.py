"""One-shot fusion's MNIST numbers are cached and read back; the float-path probe finds what it says."""
import pytest

from renaissance.paper import mnist, mnist_data, oneshot


@pytest.fixture(scope="module")
def data():
    return mnist_data.load_mnist()


@pytest.fixture(scope="module")
def parents(data, tmp_path_factory):
    with pytest.MonkeyPatch.context() as mp:  # one seed's parents for the module's tests
        mp.setenv("RENAISSANCE_DATA", str(tmp_path_factory.mktemp("data")))
        cfg = mnist.MnistConfig(epochs=1, train_fraction=0.05, seeds=(3,))
        mnist.train_or_read_seed(cfg, 3, "test", data)
        yield cfg


def test_mnist_one_shot_is_cached_beside_the_seed_and_read_back(data, parents, monkeypatch):
    first = oneshot.mnist_one_shot(parents, "test", 3, batch=200, data=data)
    assert (mnist.seed_dir(parents, 3, "test") / "one_shot_v1_batch200.json").exists()
    monkeypatch.setattr(oneshot, "fuse", lambda *a, **k: pytest.fail("recomputed instead of read back"))
    assert oneshot.mnist_one_shot(parents, "test", 3, batch=200, data=data) == first


def test_the_float_path_probe_moves_nothing_without_a_nudge_and_never_moves_weight_matching(data, parents):
    variants = ["weights-OT (paper)", "activations-OT"]
    still = oneshot.float_path_spread(parents, "test", 3, variants, relative=0.0, draws=2, batch=200, data=data)
    assert all(v["draws whose coupling moved"] == 0 and v["lowest"] == v["accuracy"] == v["highest"]
               for v in still.values())
    nudged = oneshot.float_path_spread(parents, "test", 3, variants, relative=1e-6, draws=2, batch=200, data=data)
    assert nudged["weights-OT (paper)"]["draws whose coupling moved"] == 0  # it reads no activations
    table = oneshot.spread_table({3: nudged})
    assert table.loc["weights-OT (paper)", "draws whose coupling moved"] == "0 of 2"
