"""sacrwb.VectorEnv (docs/python.md): n worlds in C++, padded arrays with masks, each world the
ParallelEnv of its seed, episodes that reset themselves; spaces as gymnasium's when importable."""
import sys
import types

import numpy as np
import pytest

import sacrwb

OVERRIDES = ["episode.steps=60", "demand.profile=high"]


def test_arrays_have_the_padded_shapes_and_slots_keep_their_agents():
    vec = sacrwb.VectorEnv(3, overrides=OVERRIDES, seed=5, max_agents=32)
    assert vec.num_envs == 3 and vec.max_agents == 32
    obs, info = vec.reset()
    assert obs.shape == (3, 32, 98) and obs.dtype == np.float32
    assert info["mask"].shape == (3, 32) and info["mask"].dtype == np.bool_
    assert info["agent_ids"].shape == (3, 32) and info["agent_ids"].dtype == np.int64
    slot_of = [{} for _ in range(3)]
    acted_total, terminated_total = 0, 0
    for _ in range(59):
        mask, ids = info["mask"], info["agent_ids"]
        assert (ids[~mask] == -1).all() and (ids[mask] >= 0).all()
        assert (obs[~mask] == 0).all() and (obs[mask] != 0).any(axis=-1).all()
        for w in range(3):
            for s in np.flatnonzero(mask[w]):
                assert slot_of[w].setdefault(ids[w, s], s) == s, "an agent keeps its slot"
        actions = np.where(mask, 0.4, 0.0).astype(np.float32)
        obs, rewards, terms, truncs, info = vec.step(actions)
        assert rewards.shape == terms.shape == truncs.shape == (3, 32)
        assert not (rewards[~mask] != 0).any(), "rewards only where an agent acted"
        assert not (terms & ~mask).any() and not truncs.any()
        acted_total += int(mask.sum())
        terminated_total += int(terms.sum())
        assert not info["episode_done"].any()
        for w in range(3):  # a terminated agent's slot is free in the next observation
            assert not (info["mask"][w] & terms[w] & (info["agent_ids"][w] == ids[w])).any()
    assert acted_total > 100 and terminated_total > 10
    # The 60th step ends every world's episode: every acting agent truncated, the worlds reset.
    mask = info["mask"]
    obs, rewards, terms, truncs, info = vec.step(np.zeros((3, 32, 1), dtype=np.float32))
    assert info["episode_done"].all()
    assert ((truncs | terms) == mask).all()
    assert all(m is not None and m["crossed"] > 0 for m in info["final_metrics"])


def test_each_world_is_the_parallel_env_of_its_seed_across_resets():
    n, seed = 2, 9
    vec = sacrwb.VectorEnv(n, overrides=OVERRIDES, seed=seed)
    envs = [sacrwb.ParallelEnv(overrides=OVERRIDES) for _ in range(n)]
    vobs, info = vec.reset()
    pobs = [e.reset(seed=seed + w)[0] for w, e in enumerate(envs)]
    for step in range(150):  # into the third episode: world w's episode k on seed + w + n k
        if step and step % 60 == 0:
            pobs = [e.reset(seed=seed + w + n * (step // 60))[0] for w, e in enumerate(envs)]
        mask, ids = info["mask"], info["agent_ids"]
        actions = np.zeros((n, vec.max_agents), dtype=np.float32)
        for w in range(n):
            assert set(ids[w][mask[w]]) == set(envs[w].agents)
            for s in np.flatnonzero(mask[w]):
                a = int(ids[w, s])
                np.testing.assert_array_equal(vobs[w, s], pobs[w][a])
                actions[w, s] = ((a + step) % 5 - 2) / 2
        vobs, vrew, vterm, vtrunc, info = vec.step(actions)
        for w in range(n):
            act = {int(ids[w, s]): actions[w, s] for s in np.flatnonzero(mask[w])}
            pobs[w], prew, pterm, ptrunc, _ = envs[w].step(act)
            for s in np.flatnonzero(mask[w]):
                a = int(ids[w, s])
                assert vrew[w, s] == prew[a] and vterm[w, s] == pterm[a]
                assert vtrunc[w, s] == ptrunc[a]


def test_bad_actions_and_too_few_slots_raise():
    vec = sacrwb.VectorEnv(2, overrides=OVERRIDES)
    vec.reset()
    assert vec.max_agents == 32
    assert sacrwb.VectorEnv(1, overrides=["network.rows=2", "network.cols=2"]).max_agents == 128
    with pytest.raises(ValueError, match=r"\(2, 32\)"):
        vec.step(np.zeros((2, 3), dtype=np.float32))
    with pytest.raises(ValueError, match="at least 1"):
        sacrwb.VectorEnv(0)
    tiny = sacrwb.VectorEnv(1, overrides=["demand.profile=high"], max_agents=1)
    tiny.reset(seed=1)
    with pytest.raises(sacrwb.Error, match="max_agents"):
        for _ in range(200):
            tiny.step(np.zeros((1, 1), dtype=np.float32))


def test_spaces_are_gymnasiums_when_it_is_importable(monkeypatch):
    env = sacrwb.ParallelEnv()
    plain = env.observation_space(None)
    assert plain["shape"] == (98,) and plain["low"] == -np.inf
    assert env.action_space(None)["low"] == -1.0

    class Box:  # gymnasium.spaces.Box's signature: low, high, shape, dtype
        def __init__(self, low, high, shape, dtype):
            self.low, self.high, self.shape, self.dtype = low, high, shape, dtype

    gym = types.ModuleType("gymnasium")
    spaces = types.ModuleType("gymnasium.spaces")
    spaces.Box = Box
    gym.spaces = spaces
    monkeypatch.setitem(sys.modules, "gymnasium", gym)
    monkeypatch.setitem(sys.modules, "gymnasium.spaces", spaces)
    box = env.action_space(None)
    assert isinstance(box, Box) and (box.low, box.high, box.shape) == (-1.0, 1.0, (1,))
    assert box.dtype is np.float32
    vec_box = sacrwb.VectorEnv(1).single_observation_space
    assert isinstance(vec_box, Box) and vec_box.shape == (98,)


def test_threads_step_the_same_worlds():
    runs = []
    for threads in (1, 3):
        vec = sacrwb.VectorEnv(5, overrides=OVERRIDES, seed=2, threads=threads)
        obs, info = vec.reset()
        out = [obs]
        for step in range(130):
            actions = np.where(info["mask"], np.float32((step % 7 - 3) / 3), 0).astype(np.float32)
            obs, rewards, terms, truncs, info = vec.step(actions)
            out += [obs, rewards, terms, truncs, info["mask"], info["agent_ids"]]
        runs.append(out)
    assert all(np.array_equal(a, b) for a, b in zip(*runs))
