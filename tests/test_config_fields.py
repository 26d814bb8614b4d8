"""Every checked field of ``TaskConfig`` and ``PPOConfig``, refused with a message that names it:
zero, negative, bool-for-int, duplicate, empty and wrong-type values, one row each."""
import pytest

from renaissance.protocol import TaskConfig
from renaissance.training import PPOConfig

GOOD = dict(name="t", env_id="Pendulum-v1", parent_kwargs=({"g": 9.0}, {"g": 11.0}), new_kwargs={"g": 10.0})

TASK_ROWS = [
    ("name", "", "TaskConfig.name must be a non-empty string"),
    ("name", 3, "TaskConfig.name must be a non-empty string"),
    ("env_id", "", "TaskConfig.env_id must be a non-empty string"),
    *[(f, v, f"TaskConfig.{f} must be a positive int") for f in ("parent_steps", "retrain_steps", "eval_episodes",
                                                                   "curve_every")
      for v in (0, -5, True, 2.0, "100")],
    ("threshold", "high", "TaskConfig.threshold must be None or a finite number"),
    ("threshold", float("nan"), "TaskConfig.threshold must be None or a finite number"),
    ("threshold", True, "TaskConfig.threshold must be None or a finite number"),
    ("equivalence_margin", 0, "TaskConfig.equivalence_margin must be None or a positive number"),
    ("equivalence_margin", -1.0, "TaskConfig.equivalence_margin must be None or a positive number"),
    ("equivalence_margin", True, "TaskConfig.equivalence_margin must be None or a positive number"),
    ("seeds", (), "TaskConfig.seeds must be a non-empty sequence of distinct non-negative ints"),
    ("seeds", (0, 0), "TaskConfig.seeds must be a non-empty sequence of distinct non-negative ints"),
    ("seeds", (-1,), "TaskConfig.seeds must be a non-empty sequence of distinct non-negative ints"),
    ("seeds", (True,), "TaskConfig.seeds must be a non-empty sequence of distinct non-negative ints"),
    ("seeds", 3, "TaskConfig.seeds must be a non-empty sequence of distinct non-negative ints"),
    ("parent_kwargs", ({"g": 9.0},), "parent_kwargs must hold the keyword arguments of 2 to"),
    ("parent_kwargs", (), "parent_kwargs must hold the keyword arguments of 2 to"),
    ("parent_kwargs", ({"g": 9.0}, 4), "parent 2's keyword arguments must be a dict"),
    ("parent_kwargs", "g", "TaskConfig.parent_kwargs must be a sequence"),
    ("new_kwargs", 5, "TaskConfig.new_kwargs must be a dict"),
    ("ppo", {"n_steps": 64}, "TaskConfig.ppo must be a PPOConfig"),
    ("trainer", "jax", "unknown trainer 'jax'"),
    ("init", "random", "unknown init 'random'"),
    ("fusion_scope", "all", "unknown fusion_scope 'all'"),
    ("align_output", "yes", "unknown align_output 'yes'"),
    ("reorder", "inverse", "unknown reorder 'inverse'"),
    ("original_optimizer", "adam", "unknown original_optimizer 'adam'"),
    ("extra_arms", ("one-shot: nothing",), "unknown extra arm 'one-shot: nothing'"),
    ("extra_arms", "one-shot: naive averaging", "TaskConfig.extra_arms must be a sequence of arm names"),
]


@pytest.mark.parametrize("field, bad, message", TASK_ROWS, ids=[f"{f}={b!r}" for f, b, _ in TASK_ROWS])
def test_every_task_field_is_checked(field, bad, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        TaskConfig(**{**GOOD, field: bad})


PPO_ROWS = [
    *[(f, v, f"PPOConfig.{f} must be a positive int") for f in ("n_steps", "batch_size", "n_epochs")
      for v in (0, -1, True, 2.0)],
    ("n_steps", 1, "PPOConfig.n_steps must be at least 2"),
    *[(f, v, f"PPOConfig.{f} must be a positive number") for f in ("learning_rate", "clip_range", "max_grad_norm")
      for v in (0, -0.1, True, "3e-4")],
    *[(f, v, f"PPOConfig.{f} must be a number in \\[0, 1\\]") for f in ("gamma", "gae_lambda") for v in (-0.1, 1.5, True)],
    *[(f, v, f"PPOConfig.{f} must be a non-negative number") for f in ("ent_coef", "vf_coef") for v in (-0.01, True)],
    ("net_arch", (), "PPOConfig.net_arch must be a sequence of positive layer widths"),
    ("net_arch", (64, 0), "PPOConfig.net_arch must be a sequence of positive layer widths"),
    ("net_arch", (64, True), "PPOConfig.net_arch must be a sequence of positive layer widths"),
    ("net_arch", 64, "PPOConfig.net_arch must be a sequence of positive layer widths"),
    ("normalize_obs", 1, "PPOConfig.normalize_obs must be True or False"),
]


@pytest.mark.parametrize("field, bad, message", PPO_ROWS, ids=[f"{f}={b!r}" for f, b, _ in PPO_ROWS])
def test_every_ppo_field_is_checked(field, bad, message):
    with pytest.raises(ValueError, match=message):
        PPOConfig(**{field: bad})


def test_good_values_pass_and_are_normalised():
    config = TaskConfig(**GOOD, seeds=[2, 0], equivalence_margin=0.5, threshold=-3)
    assert config.seeds == (2, 0) and config.parent_kwargs == ((("g", 9.0),), (("g", 11.0),))
    assert PPOConfig(net_arch=[32, 16]).net_arch == (32, 16)
