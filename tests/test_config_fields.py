"""Every checked field of ``TaskConfig`` and ``PPOConfig``, refused with a message that names it:
zero, negative, bool-for-int, duplicate, empty and wrong-type values, one row each."""
import pytest

from renaissance.rl.taskconfig import TaskConfig
from renaissance.rl.training import PPOConfig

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


def test_job_names_are_built_and_read_back_here():
    from renaissance.rl.taskconfig import arms_of, is_one_shot, original_index, parent_index, parents_of

    three = TaskConfig(**{**GOOD, "parent_kwargs": ({"g": 9.0}, {"g": 10.5}, {"g": 11.0})})
    assert parents_of(three) == ("parent 1", "parent 2", "parent 3")
    assert arms_of(three) == ("new", "fused", "original 1", "original 2", "original 3", "naive averaging")
    assert [original_index(a) for a in arms_of(three)] == [None, None, 0, 1, 2, None]
    assert [parent_index(p) for p in parents_of(three)] == [0, 1, 2]
    assert original_index("parent 1") is None and parent_index("original 1") is None
    assert original_index("original 0") is None and original_index("original x") is None
    assert original_index("copy 2") is None and parent_index("parent") is None
    assert is_one_shot("one-shot: naive averaging") and not is_one_shot("fused")


def test_the_parents_count_is_checked_at_both_ends_and_the_new_domain_is_named():
    from renaissance.rl.seeds import MAX_PARENTS

    many = tuple({"g": float(k)} for k in range(MAX_PARENTS))
    assert len(TaskConfig(**{**GOOD, "parent_kwargs": many}).parent_kwargs) == MAX_PARENTS  # the most allowed
    with pytest.raises(ValueError, match=f"2 to {MAX_PARENTS} parents' variants, got {MAX_PARENTS + 1}"):
        TaskConfig(**{**GOOD, "parent_kwargs": many + ({"g": 99.0},)})
    with pytest.raises(ValueError, match=r"^new domain: keyword arguments must be a dict or \(name, value\) pairs"):
        TaskConfig(**{**GOOD, "new_kwargs": ((1, 2),)})
    with pytest.raises(ValueError, match=r"^parent 2: keyword arguments must be a dict or \(name, value\) pairs"):
        TaskConfig(**{**GOOD, "parent_kwargs": ({"g": 9.0}, (("g",),))})
    assert TaskConfig(**GOOD).domains() == {"parent 1": {"g": 9.0}, "parent 2": {"g": 11.0}, "new domain": {"g": 10.0}}


def test_a_refusal_names_the_value_and_its_type():
    for field, bad, tail in (("parent_steps", 2.0, "got 2.0 (float)"), ("name", "", "got '' (str)"),
                             ("threshold", "x", "got 'x' (str)"), ("equivalence_margin", -1, "got -1 (int)"),
                             ("ppo", {}, "got {} (dict)"), ("seeds", (0, 0), "got (0, 0) (tuple)"),
                             ("parent_kwargs", "g", "got 'g' (str)"), ("parent_kwargs", ({"g": 1.0}, 4), "got 4 (int)"),
                             ("new_kwargs", 5, "got 5 (int)"), ("extra_arms", "x", "got 'x' (str)")):
        with pytest.raises(ValueError) as raised:
            TaskConfig(**{**GOOD, field: bad})
        assert str(raised.value).endswith(tail), str(raised.value)
    assert TaskConfig(**GOOD, extra_arms=("one-shot: naive averaging",)).extra_arms == ("one-shot: naive averaging",)
    listed = TaskConfig(**GOOD, extra_arms=["one-shot: naive averaging"])
    assert listed.extra_arms == ("one-shot: naive averaging",) and isinstance(listed.extra_arms, tuple)  # hashable


def test_kw_gives_lists_back_as_tuples():
    from renaissance.rl.taskconfig import kw

    assert kw((("quadrants", [1, 2]), ("mass", 1.0))) == {"quadrants": (1, 2), "mass": 1.0}


def test_a_misspelt_field_names_its_close_match():
    base = dict(name="x", env_id="y", parent_kwargs=({"a": 1}, {"a": 2}), new_kwargs={"a": 3})
    with pytest.raises(TypeError, match=r"^TaskConfig has no field 'treshold'; did you mean 'threshold'\?$"):
        TaskConfig(**base, treshold=1.0)
    with pytest.raises(TypeError, match=r"^PPOConfig has no field 'n_step'; did you mean 'n_steps'\?$"):
        PPOConfig(n_step=1024)
    with pytest.raises(TypeError, match=r"^PPOConfig has no field 'zzz'; its fields: learning_rate, n_steps, "):
        PPOConfig(zzz=1)
    assert TaskConfig(**base, threshold=1.0).threshold == 1.0  # the right spelling still makes a config
