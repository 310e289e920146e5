"""Trains a small Soft Actor-Critic policy in Python on sacrwb.ParallelEnv, then compares it
with the 'fcfs' rule on the same evaluation worlds (docs/python.md).

Every vehicle in the control zone is an agent; all share one policy, as in `sacrwb train`.
Torch comes from Debian's python3-torch (`bash scripts/setup.sh python`). Run from the
repository root after the build:

    PYTHONPATH=build/python /usr/bin/python3 python/examples/train_sac.py [--episodes 40]
"""
import argparse
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

import sacrwb


def mlp(inputs, outputs, hidden):
    return nn.Sequential(nn.Linear(inputs, hidden), nn.ReLU(), nn.Linear(hidden, hidden),
                         nn.ReLU(), nn.Linear(hidden, outputs))


class Actor(nn.Module):
    """a = tanh(u), u ~ N(mean, std): the squashed Gaussian of SAC."""

    def __init__(self, obs_dim, hidden):
        super().__init__()
        self.body = mlp(obs_dim, 2, hidden)

    def forward(self, obs):
        out = self.body(obs)
        return out[:, :1], out[:, 1:].clamp(-5.0, 2.0)

    def sample(self, obs):
        mean, log_std = self(obs)
        u = mean + torch.randn_like(mean) * log_std.exp()
        a = torch.tanh(u)
        # log N(u) minus the log-determinant of tanh, written stably.
        log_prob = (-0.5 * ((u - mean) / log_std.exp()) ** 2 - log_std - 0.5 * np.log(2 * np.pi)
                    - 2 * (np.log(2) - u - F.softplus(-2 * u)))
        return a, log_prob.sum(1, keepdim=True)


class Replay:
    def __init__(self, obs_dim, capacity):
        self.obs = np.zeros((capacity, obs_dim), np.float32)
        self.next_obs = np.zeros((capacity, obs_dim), np.float32)
        self.act = np.zeros((capacity, 1), np.float32)
        self.rew = np.zeros((capacity, 1), np.float32)
        self.done = np.zeros((capacity, 1), np.float32)
        self.size, self.head = 0, 0

    def add(self, o, a, r, o2, done):
        i = self.head
        self.obs[i], self.act[i], self.rew[i], self.next_obs[i], self.done[i] = o, a, r, o2, done
        self.head = (i + 1) % len(self.obs)
        self.size = min(self.size + 1, len(self.obs))

    def sample(self, n, rng):
        i = rng.integers(0, self.size, n)
        return [torch.from_numpy(x[i]) for x in
                (self.obs, self.act, self.rew, self.next_obs, self.done)]


class Sac:
    def __init__(self, obs_dim, hidden=128, gamma=0.99, tau=0.005, lr=3e-4):
        self.actor = Actor(obs_dim, hidden)
        self.q1, self.q2 = mlp(obs_dim + 1, 1, hidden), mlp(obs_dim + 1, 1, hidden)
        self.q1_target, self.q2_target = mlp(obs_dim + 1, 1, hidden), mlp(obs_dim + 1, 1, hidden)
        self.q1_target.load_state_dict(self.q1.state_dict())
        self.q2_target.load_state_dict(self.q2.state_dict())
        self.log_alpha = torch.tensor(np.log(0.1), requires_grad=True)
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=lr)
        self.q_opt = torch.optim.Adam([*self.q1.parameters(), *self.q2.parameters()], lr=lr)
        self.alpha_opt = torch.optim.Adam([self.log_alpha], lr=lr)
        self.gamma, self.tau, self.target_entropy = gamma, tau, -1.0

    def act(self, obs, explore):
        with torch.no_grad():
            x = torch.from_numpy(obs)
            a = self.actor.sample(x)[0] if explore else torch.tanh(self.actor(x)[0])
        return a.numpy()[:, 0]

    def update(self, batch):
        o, a, r, o2, done = batch
        alpha = self.log_alpha.exp().detach()
        with torch.no_grad():
            a2, logp2 = self.actor.sample(o2)
            x2 = torch.cat([o2, a2], 1)
            q_next = torch.min(self.q1_target(x2), self.q2_target(x2)) - alpha * logp2
            y = r + self.gamma * (1 - done) * q_next
        x = torch.cat([o, a], 1)
        q_loss = F.mse_loss(self.q1(x), y) + F.mse_loss(self.q2(x), y)
        self.q_opt.zero_grad()
        q_loss.backward()
        self.q_opt.step()
        a_new, logp = self.actor.sample(o)
        x_new = torch.cat([o, a_new], 1)
        actor_loss = (alpha * logp - torch.min(self.q1(x_new), self.q2(x_new))).mean()
        self.actor_opt.zero_grad()
        actor_loss.backward()
        self.actor_opt.step()
        alpha_loss = -(self.log_alpha * (logp.detach() + self.target_entropy)).mean()
        self.alpha_opt.zero_grad()
        alpha_loss.backward()
        self.alpha_opt.step()
        with torch.no_grad():
            for net, target in ((self.q1, self.q1_target), (self.q2, self.q2_target)):
                for p, tp in zip(net.parameters(), target.parameters()):
                    tp.mul_(1 - self.tau).add_(self.tau * p)


def stacked(obs, agents, dim):
    """The agents' observations as one (n, dim) batch."""
    return np.stack([obs[a] for a in agents]) if agents else np.zeros((0, dim), np.float32)


def train(args):
    rng = np.random.default_rng(args.seed)
    torch.manual_seed(args.seed)
    env = sacrwb.ParallelEnv(overrides=[f"demand.profile={args.demand}",
                                        f"episode.steps={args.steps}"])
    space = env.observation_space(None)  # gymnasium's Box when importable, else a dict
    dim = (space["shape"] if isinstance(space, dict) else space.shape)[0]
    sac, replay = Sac(dim), Replay(dim, 200_000)
    transitions = 0
    for episode in range(args.episodes):
        obs, _ = env.reset(seed=args.seed + episode)
        started, returns = time.time(), 0.0
        while env.steps < args.steps:
            agents = list(env.agents)
            x = stacked(obs, agents, dim)
            if transitions < args.warmup:
                acts = rng.uniform(-1, 1, len(agents)).astype(np.float32)
            else:
                acts = sac.act(x, explore=True)
            next_obs, rewards, terms, truncs, _ = env.step(dict(zip(agents, acts)))
            for k, a in enumerate(agents):
                # A terminated agent has crossed (or left): no bootstrap; a truncated one has.
                o2 = next_obs[a] if a in next_obs else np.zeros(dim, np.float32)
                replay.add(x[k], acts[k], rewards[a], o2, float(terms[a]))
                returns += rewards[a]
                transitions += 1
                if transitions >= args.warmup and transitions % 2 == 0:
                    sac.update(replay.sample(args.batch, rng))
            obs = next_obs
        m = env.metrics()
        print(f"episode {episode + 1:3d}: return {returns:8.1f}  delay {m['delay_s']:6.2f} s  "
              f"collisions {int(m['collisions']):3d}  crossed {int(m['crossed']):4d}  "
              f"({time.time() - started:.1f} s)", flush=True)
    return sac


def evaluate(sac, args):
    """The trained policy and fcfs on the same evaluation worlds, as `sacrwb simulate`."""
    overrides = [f"demand.profile={args.demand}", "episode.steps=1000"]
    env = sacrwb.ParallelEnv(overrides=overrides)
    ours, fcfs = [], []
    for seed in range(1001, 1001 + args.eval_seeds):
        obs, _ = env.reset(seed=seed)
        while env.steps < 1000:
            agents = list(env.agents)
            acts = sac.act(stacked(obs, agents, sac.actor.body[0].in_features), explore=False)
            obs, _, _, _, _ = env.step(dict(zip(agents, acts)))
        ours.append(env.metrics())
        fcfs.append(sacrwb.simulate("fcfs", overrides=overrides, seed=seed, steps=1000))
    for name, runs in (("python-sac", ours), ("fcfs", fcfs)):
        delay = np.mean([m["delay_s"] for m in runs])
        collisions = sum(m["collisions"] for m in runs)
        crossed = sum(m["crossed"] for m in runs)
        print(f"{name:>10}: delay {delay:6.2f} s, {int(collisions)} collisions in "
              f"{int(crossed)} crossings, {args.eval_seeds} seeds x 1000 s")
    return ours, fcfs


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=40)
    p.add_argument("--steps", type=int, default=300, help="decision steps per training episode")
    p.add_argument("--demand", default="medium")
    p.add_argument("--warmup", type=int, default=1000, help="transitions of random actions")
    p.add_argument("--batch", type=int, default=128)
    p.add_argument("--eval-seeds", type=int, default=3)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--out", help="save the actor's state_dict here")
    args = p.parse_args()
    torch.set_num_threads(1)
    sac = train(args)
    evaluate(sac, args)
    if args.out:
        torch.save(sac.actor.state_dict(), args.out)


if __name__ == "__main__":
    main()
