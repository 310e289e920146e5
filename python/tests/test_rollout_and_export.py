"""The Python side equals the C++ side (docs/python.md): a ParallelEnv rollout equals the
trainer's environment bit for bit, a shipped model evaluated from Python gives `sacrwb eval`'s
metrics, and an exported policy's numpy forward pass equals the C++ actor."""
import json
import os
import struct
import subprocess

import numpy as np
import pytest

import sacrwb
import sacrwb_numpy

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
MODELS = os.environ.get("SACRWB_MODELS", os.path.join(ROOT, "models"))
CLI = os.environ.get("SACRWB_CLI", os.path.join(ROOT, "build", "src", "sacrwb"))
REFERENCE = os.environ.get("SACRWB_REFERENCE_ROLLOUT",
                           os.path.join(ROOT, "build", "python", "reference_rollout"))


def fixed_action(agent, step):
    # reference_rollout.cpp's fixed_action, in float32 arithmetic as there.
    return np.float32((agent * 7 + step * 3) % 21 - 10) / np.float32(10)


def python_rollout(overrides, seed, steps):
    """The records reference_rollout writes, rebuilt from sacrwb.ParallelEnv."""
    env = sacrwb.ParallelEnv(overrides=overrides)
    obs, _ = env.reset(seed=seed)
    out = bytearray()
    while True:
        actions = {a: np.array([fixed_action(a, env.steps)], dtype=np.float32) for a in env.agents}
        out += b"S" + struct.pack("<q", len(actions))
        for a in env.agents:
            out += struct.pack("<q", a) + obs[a].astype("<f4").tobytes() + actions[a].tobytes()
        obs, rewards, terms, truncs, infos = env.step(actions)
        out += b"T" + struct.pack("<q", len(rewards))
        for a in rewards:  # in agent order, as the C++ transitions
            out += struct.pack("<qdBB", a, rewards[a], terms[a], truncs[a])
        outcomes = env.outcomes
        assert all(info["outcomes"] == outcomes for info in infos.values())
        out += b"O" + struct.pack("<q", len(outcomes))
        for a, collided in outcomes.items():
            out += struct.pack("<qB", a, collided)
        if env.steps == steps:
            assert not env.agents
            return bytes(out), env.metrics()


@pytest.mark.parametrize("overrides", [
    ["episode.steps=150", "demand.profile=high"],
    ["episode.steps=150", "demand.profile=high", "world.rv_rate=0.5"],  # human drivers too
    ["episode.steps=150", "algorithm=safe-sac", "world.rv_rate=0.5"],   # the manager's layer
])
def test_a_python_rollout_equals_the_cpp_rollout_bit_for_bit(tmp_path, overrides):
    reference = tmp_path / "rollout.bin"
    subprocess.run([REFERENCE, str(reference), "11", *overrides], check=True)
    ours, metrics = python_rollout(overrides, 11, 150)
    theirs = reference.read_bytes()
    assert len(theirs) > 10000 and metrics["crossed"] > 10
    assert ours == theirs


def test_a_shipped_model_from_python_gives_the_metrics_of_sacrwb_eval():
    run = os.path.join(MODELS, "sac-rwb-medium")
    steps, seed = 300, 1001
    out = subprocess.run([CLI, "eval", "--run", run, "--seeds", "1", "--first-seed", str(seed),
                          "--episodes", "1", "--min-crossed", "0", "--steps", str(steps),
                          "--format", "json"],
                         check=True, capture_output=True, text=True).stdout
    expected = json.loads(out)
    # eval's protocol: test mode, no warm-up exclusion, episode e of seed s on derive_seed(s, e).
    policy = sacrwb.load_policy(run)
    env = sacrwb.ParallelEnv(config=os.path.join(run, "config.toml"),
                             overrides=["world.mode=test", "world.warmup_s=0",
                                        f"episode.steps={steps}"])
    obs, _ = env.reset(seed=sacrwb.derive_seed(seed, 0))
    while env.steps < steps:
        obs, _, _, _, _ = env.step(policy(obs))
    got = env.metrics()
    assert got["crossed"] > 50
    for key in ("crossed", "collisions", "delay_s", "awt_s", "throughput_vph", "mean_speed_mps",
                "pet_events", "longest_wait_s"):
        assert got[key] == pytest.approx(expected[key], rel=1e-9, abs=1e-9), key


@pytest.mark.parametrize("model", ["sac-rwb-medium", "safe-sac"])
def test_an_exported_policy_in_numpy_equals_the_cpp_actor(tmp_path, model):
    run = os.path.join(MODELS, model)
    subprocess.run([CLI, "export", "--run", run, "--out", str(tmp_path), "--format",
                    "safetensors"], check=True, capture_output=True)
    exported = sacrwb_numpy.NumpyPolicy(str(tmp_path / "policy.safetensors"))
    assert exported.metadata["algorithm"] in ("sac", "safe-sac")
    assert "[sac]" in exported.metadata["config"]
    cpp = sacrwb.load_policy(run)
    assert exported.obs_dim == cpp.obs_dim
    # Observations the policy meets, and wide random ones.
    env = sacrwb.ParallelEnv(config=os.path.join(run, "config.toml"),
                             overrides=["episode.steps=200", "demand.profile=high"])
    obs, _ = env.reset(seed=4)
    seen = []
    while env.steps < 200:
        seen += list(obs.values())
        obs, _, _, _, _ = env.step(cpp(obs))
    rng = np.random.default_rng(0)
    x = np.concatenate([np.stack(seen), rng.normal(0, 2, (256, cpp.obs_dim)).astype(np.float32)])
    assert len(seen) > 100
    np.testing.assert_allclose(exported(x), cpp(x), rtol=0, atol=1e-6)
    assert exported(x[0]).shape == (1,)


def test_export_refuses_what_it_cannot_export_and_the_reader_bad_files(tmp_path):
    r = subprocess.run([CLI, "export", "--run", os.path.join(MODELS, "wang-medium"), "--out",
                        str(tmp_path / "w"), "--format", "safetensors"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "Q-network" in r.stderr
    r = subprocess.run([CLI, "export", "--run", os.path.join(MODELS, "sac-rwb-medium"), "--out",
                        str(tmp_path / "w"), "--format", "onnx"], capture_output=True, text=True)
    assert r.returncode == 2 and "checkpoint, safetensors" in r.stderr
    bad = tmp_path / "bad.safetensors"
    bad.write_bytes(struct.pack("<Q", 1000) + b"{}")
    with pytest.raises(ValueError, match="past the end"):
        sacrwb_numpy.load_safetensors(str(bad))
    bad.write_bytes(struct.pack("<Q", 2) + b"{}")
    with pytest.raises(ValueError, match="not a policy"):
        sacrwb_numpy.NumpyPolicy(str(bad))
