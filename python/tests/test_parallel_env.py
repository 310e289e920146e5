"""The sacrwb module's contract (docs/python.md): PettingZoo-style parallel API over the
built-in simulator, the CLI's config and errors, the rule controllers."""
import numpy as np
import pytest

import sacrwb


def test_reset_and_step_have_the_parallel_api_shapes():
    # High demand: vehicles are in the control zone when the episode ends.
    env = sacrwb.ParallelEnv(overrides=["episode.steps=80", "demand.profile=high"])
    obs, infos = env.reset(seed=3)
    assert isinstance(obs, dict) and isinstance(infos, dict)
    assert set(obs) == set(env.agents) == set(infos)
    dim = env.observation_space(None)["shape"][0]
    assert dim == 98  # the paper's observation
    assert env.action_space(None)["low"] == -1.0 and env.action_space(None)["high"] == 1.0
    seen, ended, empty_steps = set(), set(), 0
    for _ in range(80):
        agents = list(env.agents)
        empty_steps += not agents
        for o in obs.values():
            assert o.dtype == np.float32 and o.shape == (dim,)
        obs, rewards, terms, truncs, infos = env.step({a: 0.3 for a in agents})
        assert set(rewards) == set(terms) == set(truncs) == set(infos) == set(agents)
        for a in agents:
            assert isinstance(rewards[a], float)
            assert {"r_eff", "r_safe", "outcomes"} <= set(infos[a])
            if terms[a]:
                ended.add(a)
        seen.update(agents)
        if env.agents or not any(truncs.values()):  # at truncation: the final observations
            assert set(obs) == set(env.agents)
    assert len(seen) > 10 and ended, "agents appear and leave"
    assert env.agents == [] and env.done, "the end of the episode truncates every agent"
    assert truncs and any(truncs.values())
    assert all(truncs[a] != terms[a] for a in truncs), "each agent ends one way"
    with pytest.raises(ValueError):
        env.step({})
    assert env.metrics()["crossed"] > 0


def test_equal_seeds_give_equal_runs():
    env = sacrwb.ParallelEnv(overrides=["episode.steps=60"])

    def run(seed):
        obs, _ = env.reset(seed=seed)
        out = []
        while env.agents or env.steps < 60:
            _, rewards, _, truncs, _ = env.step({a: np.float32(-0.2) for a in env.agents})
            out.append(sorted(rewards.items()))
            if env.steps >= 60:
                break
        return out

    assert run(5) == run(5)
    assert run(5) != run(6)


def test_actions_must_name_every_agent():
    env = sacrwb.ParallelEnv()
    env.reset(seed=1)
    for _ in range(30):
        if env.agents:
            break
        env.step({})
    assert env.agents
    with pytest.raises(KeyError):
        env.step({})
    with pytest.raises(ValueError):
        env.step({a: np.zeros(3, dtype=np.float32) for a in env.agents})


def test_bad_config_raises_the_clis_message():
    with pytest.raises(ValueError, match="world.rv_rate"):
        sacrwb.ParallelEnv(overrides=["world.rv_rate=2"])
    with pytest.raises(ValueError, match="nothere"):
        sacrwb.ParallelEnv(overrides=["nothere.x=1"])
    with pytest.raises(ValueError, match="fcfs"):
        sacrwb.simulate("warp")


def test_rule_controllers_run_from_python_like_simulate():
    assert "aim" in sacrwb.rule_controllers() and "fcfs" in sacrwb.rule_controllers()
    m = sacrwb.simulate("fcfs", steps=200, seed=1)
    assert m["crossed"] > 0 and m["collisions"] == 0
    assert m == sacrwb.simulate("fcfs", steps=200, seed=1)
    grid = sacrwb.simulate("aim", overrides=["network.rows=2", "network.cols=2"], steps=200)
    assert grid["crossings"] > grid["crossed"]


def test_a_grid_is_one_environment_with_network_wide_agents_and_metrics():
    env = sacrwb.ParallelEnv(overrides=["network.rows=2", "network.cols=2", "episode.steps=120"])
    obs, _ = env.reset(seed=1)
    nodes = set()
    while not env.done:
        nodes.update(a % 4 for a in env.agents)  # agent id = vehicle id x 4 + intersection
        obs, *_ = env.step({a: 0.5 for a in env.agents})
    m = env.metrics()
    assert nodes == {0, 1, 2, 3}
    assert m["crossings"] >= m["crossed"] > 0 and m["travel_time_s"] > 0


def test_a_shipped_policy_drives_the_environment_from_python():
    import os
    root = os.path.join(os.path.dirname(__file__), "..", "..")
    policy = sacrwb.load_policy(os.path.join(root, "models", "sac-rwb-medium"))
    assert policy.obs_dim == 98
    env = sacrwb.ParallelEnv(overrides=["episode.steps=60"])
    obs, _ = env.reset(seed=2)
    acted = 0
    while env.steps < 60:
        actions = policy(obs)
        assert set(actions) == set(obs)
        for a in actions.values():
            assert a.shape == (1,) and -1.0 <= a[0] <= 1.0
        if obs:  # batched equals one by one
            batch = np.stack(list(obs.values()))
            np.testing.assert_array_equal(policy(batch), np.concatenate(list(actions.values())))
            acted += len(obs)
        obs, _, _, _, _ = env.step(actions)
    assert acted > 20
    with pytest.raises(ValueError):
        policy(np.zeros(5, dtype=np.float32))
    with pytest.raises(ValueError):
        sacrwb.load_policy(os.path.join(root, "models", "wang-medium"))
