"""What the agents do: behaviour recorded beside the returns, without moving a number, and labelled by
a stated rule."""
import numpy as np

from renaissance.analysis import behaviour
from renaissance.paper import configs
from renaissance.rl.episodes import evaluate_episodes, make_vec_env
from renaissance.rl.taskconfig import kw
from renaissance.rl.training import PPOConfig, new_ppo


def test_recording_behaviour_moves_no_return_and_a_fall_is_a_fall():
    task = configs.section_config("walker2d", "smoke")
    model = new_ppo(PPOConfig(n_steps=64), make_vec_env(task.env_id, kw(task.new_kwargs), 0, False), 0)
    body = []
    with_body, _ = evaluate_episodes(model, task.env_id, kw(task.new_kwargs), 2, 100, None, body)
    without, _ = evaluate_episodes(model, task.env_id, kw(task.new_kwargs), 2, 100, None)
    assert with_body == without and len(body) == 2
    for b, r in zip(body, with_body):
        row = behaviour.label(task, b, r)
        assert set(row) >= {"metres", "velocity", "fell", "gait"}
        # an untrained walker falls long before the time limit, and the simulator says so
        assert b["steps"] < 1000 and row["fell"] and row["gait"] == "falls"
        assert abs(row["metres"]) < behaviour.WALKS_METRES


def test_gait_labels_follow_the_stated_threshold():
    assert behaviour.gait(behaviour.WALKS_METRES, False) == "walks"
    assert behaviour.gait(np.nextafter(behaviour.WALKS_METRES, 0), False) == "stands"
    assert behaviour.gait(30.0, True) == "falls"  # a fall ends the episode, however far it got


def test_the_table_counts_gaits_per_job_over_seeds():
    walk = {"return": 1700.0, "steps": 1000, "metres": 17.0, "velocity": 1.03, "fell": False, "gait": "walks"}
    stand = dict(walk, metres=0.4, gait="stands")
    fall = dict(walk, steps=80, fell=True, gait="falls")
    b = {0: {"fused": [stand, stand], "new": [walk, fall]}, 1: {"fused": [stand, walk], "new": [fall, fall]}}
    t = behaviour.table(b)
    assert t.loc["fused", "share that walk"] == 0.25 and t.loc["fused", "seeds with a walking episode"] == 1
    assert t.loc["new", "share that fall"] == 0.75 and t.loc["new", "metres (max)"] == 17.0
    assert list(behaviour.per_seed(b)["new"]) == [0.5, 0.0]


def test_the_behaviour_columns_beside_a_returns_table_count_episodes():
    walk = {"return": 1700.0, "steps": 1000, "metres": 17.0, "velocity": 1.03, "fell": False, "gait": "walks"}
    stand = dict(walk, metres=1.0, gait="stands")
    b = {0: {"fused": [stand, stand], "new": [walk, stand]}, 1: {"fused": [stand, walk], "new": [walk, walk]}}
    cols = behaviour.columns(b)
    assert cols.loc["fused", "episodes that walk"] == "1 of 4" and cols.loc["new", "episodes that walk"] == "3 of 4"
    assert cols.loc["new", "metres (mean)"] == "13.0"
    reach = {"return": -3.0, "steps": 50, "share within tolerance": 0.5}
    fetch = {0: {"fused": [dict(reach, **{"success within tolerance at the end": True}),
                           dict(reach, **{"success within tolerance at the end": False})]}}
    assert behaviour.columns(fetch).loc["fused", "success"] == "50% of 2"
    reacher = {0: {"new": [{"return": 1.0, "steps": 150, "steps at target": 12}, {"return": 2.0, "steps": 150, "steps at target": 3}]}}
    assert behaviour.columns(reacher).loc["new", "steps at target (mean)"] == "7.5"


def test_the_gait_claim_calls_arms_identical_only_when_their_episodes_are():
    from renaissance.analysis import verdicts
    from renaissance.paper import claims
    stand = {"return": 900.0, "steps": 1000, "metres": 0.4, "velocity": 0.02, "fell": False, "gait": "stands"}
    walk = dict(stand, **{"return": 1600.0, "metres": 17.0, "gait": "walks"})
    b = {s: {"fused": [dict(stand, **{"return": 900.0 + s})], "new": [dict(stand, **{"return": 950.0 + s})],
             "naive averaging": [dict(stand, **{"return": 900.0 + s})], "original 1": [walk if s == 2 else stand]}
         for s in range(5)}
    assert behaviour.same_agents(b, "fused", "naive averaging") and not behaviour.same_agents(b, "fused", "new")
    versus = claims.locomotion_behaviour("Walker2d", b)[1]
    tests = {t.b: t for part in versus.parts for t in part.comparisons}
    assert tests["naive averaging"].identical and not tests["new"].identical and tests["new"].zero
    assert versus.registered == verdicts.NOT_TESTABLE  # naive averaging is the fused agent in every seed
    # amended: the fused agent is not above an arm that is itself, so "above every rival" is refuted, naming it
    assert versus.verdict == "refuted" and "OT fusion is naive averaging here" in versus.label.why
    without_naive = {s: {arm: e for arm, e in arms.items() if arm != "naive averaging"} for s, arms in b.items()}
    # fused and new differ in their episodes yet both walk in none: undecided, not untestable
    assert claims.locomotion_behaviour("Walker2d", without_naive)[1].verdict == verdicts.INCONCLUSIVE
