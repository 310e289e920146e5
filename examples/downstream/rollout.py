"""One episode of the shipped SAC-RWB policy in ParallelEnv, from an installed sacrwb.

    python3 examples/downstream/rollout.py [SEED] [STEPS]

prints the episode's delay, crossings and collisions and a checksum of every action taken.
'models/sac-rwb-medium' is found in the installed data folder (docs/install.md), so this runs
from any directory, with no checkout and no PYTHONPATH.
"""

import hashlib
import sys

import numpy as np

import sacrwb


def rollout(seed, steps):
    """The episode's metrics and the SHA-256 of its actions, agent by agent, step by step."""
    policy = sacrwb.load_policy("models/sac-rwb-medium")
    env = sacrwb.ParallelEnv(overrides=[f"episode.steps={steps}"])
    obs, _ = env.reset(seed=seed)
    digest = hashlib.sha256()
    while not env.done:
        actions = policy(obs)
        for agent in sorted(actions):
            digest.update(np.int64(agent).tobytes() + actions[agent].tobytes())
        obs, _, _, _, _ = env.step(actions)
    return env.metrics(), digest.hexdigest()


def main():
    seed = int(sys.argv[1]) if len(sys.argv) > 1 else 2
    steps = int(sys.argv[2]) if len(sys.argv) > 2 else 120
    metrics, digest = rollout(seed, steps)
    print(f"sacrwb {sacrwb.__version__} ({sacrwb.__file__})")
    for key in ("delay_s", "crossed", "collisions"):
        print(key, metrics[key])
    print("actions_sha256", digest)


if __name__ == "__main__":
    main()
