#!/usr/bin/env python3
"""A short PyTorch Soft Actor-Critic on evade.VecEnv that exports its actor as an evade model
file and evaluates it with `evade eval` (docs/python.md, "Interop").

    PYTHONPATH=build/python /usr/bin/python3 examples/python/sac_torch.py --seconds 60 \
        --out runs/torch_sac [--evade build/bin/evade]

It shows the path, not a result: a minute of training is far from the hours the shipped policy
took (`evade train`, docs/sac.md). The actor is an SB3-style SAC actor (latent_pi, mu, log_std),
so evade.export_actor writes its state_dict unchanged; evade-codegen and the firmware take it.
"""

import argparse
import json
import pathlib
import shutil
import subprocess
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

import evade

ROOT = pathlib.Path(__file__).resolve().parents[2]


class Actor(nn.Module):
    """Stable-Baselines3's SAC actor layout: its state_dict names are the model file's."""

    def __init__(self, obs_dim, hidden):
        super().__init__()
        layers, last = [], obs_dim
        for width in hidden:
            layers += [nn.Linear(last, width), nn.ReLU()]
            last = width
        self.latent_pi = nn.Sequential(*layers)
        self.mu = nn.Linear(last, 6)
        self.log_std = nn.Linear(last, 6)

    def forward(self, obs):
        h = self.latent_pi(obs)
        return self.mu(h), self.log_std(h).clamp(-20, 2)

    def sample(self, obs):
        mu, log_std = self(obs)
        std = log_std.exp()
        u = mu + std * torch.randn_like(mu)
        a = torch.tanh(u)
        log_prob = (-0.5 * ((u - mu) / std) ** 2 - log_std - 0.5 * np.log(2 * np.pi)).sum(-1)
        log_prob -= torch.log(1 - a.pow(2) + 1e-6).sum(-1)
        return a, log_prob

    def deterministic(self, obs):
        return torch.tanh(self(obs)[0])


class Critic(nn.Module):
    def __init__(self, obs_dim, hidden):
        super().__init__()
        def q():
            layers, last = [], obs_dim + 6
            for width in hidden:
                layers += [nn.Linear(last, width), nn.ReLU()]
                last = width
            return nn.Sequential(*layers, nn.Linear(last, 1))
        self.q1, self.q2 = q(), q()

    def forward(self, obs, act):
        x = torch.cat([obs, act], -1)
        return self.q1(x).squeeze(-1), self.q2(x).squeeze(-1)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True, help="output directory (policy.safetensors, eval.json)")
    p.add_argument("--seconds", type=float, default=60.0, help="training wall-time budget [s]")
    p.add_argument("--num-envs", type=int, default=4)
    p.add_argument("--threads", type=int, default=2, help="C++ environment threads")
    p.add_argument("--hidden", type=int, nargs="+", default=[64, 64])
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--dataset", default="combined")
    p.add_argument("--reward-scale", type=float, default=0.01)
    p.add_argument("--eval-episodes", type=int, default=10)
    p.add_argument("--evade", default=shutil.which("evade") or str(ROOT / "build" / "bin" / "evade"),
                   help="the evade CLI for the final `evade eval`")
    args = p.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    torch.manual_seed(args.seed)
    torch.set_num_threads(1)
    rng = np.random.default_rng(args.seed)

    env = evade.VecEnv(num_envs=args.num_envs, dataset=args.dataset, obs_layout="rich",
                       seed=args.seed, threads=args.threads)
    obs_dim, n = env.obs_dim, env.num_envs
    actor, critic = Actor(obs_dim, args.hidden), Critic(obs_dim, args.hidden)
    target = Critic(obs_dim, args.hidden)
    target.load_state_dict(critic.state_dict())
    log_alpha = torch.zeros(1, requires_grad=True)
    opt_actor = torch.optim.Adam(actor.parameters(), lr=3e-4)
    opt_critic = torch.optim.Adam(critic.parameters(), lr=3e-4)
    opt_alpha = torch.optim.Adam([log_alpha], lr=3e-4)
    gamma, tau, batch, start = 0.99, 0.005, 128, 1000

    size = 200_000
    buf_o = np.zeros((size, obs_dim), np.float32)
    buf_a = np.zeros((size, 6), np.float32)
    buf_r = np.zeros(size, np.float32)
    buf_o2 = np.zeros((size, obs_dim), np.float32)
    buf_d = np.zeros(size, np.float32)
    count = 0

    obs, _ = env.reset()
    t0, steps, updates, episodes, outcomes = time.monotonic(), 0, 0, 0, {}
    while time.monotonic() - t0 < args.seconds:
        if count < start:
            action = rng.uniform(-1, 1, (n, 6)).astype(np.float32)
        else:
            with torch.no_grad():
                action = actor.sample(torch.from_numpy(obs))[0].numpy()
        obs2, reward, terminated, truncated, info = env.step(action)
        # Bootstrapping continues through a time-limit truncation, from the episode's last obs.
        next_obs = np.where(info["_final_observation"][:, None], info["final_observation"], obs2)
        idx = np.arange(count, count + n) % size
        buf_o[idx], buf_a[idx], buf_r[idx] = obs, action, reward * args.reward_scale
        buf_o2[idx], buf_d[idx] = next_obs, terminated
        count += n
        steps += n
        for i in np.flatnonzero(terminated | truncated):
            episodes += 1
            outcomes[info["outcome"][i]] = outcomes.get(info["outcome"][i], 0) + 1
        obs = obs2
        if count < start:
            continue
        j = rng.integers(0, min(count, size), batch)
        o, a, r = map(torch.from_numpy, (buf_o[j], buf_a[j], buf_r[j]))
        o2, d = torch.from_numpy(buf_o2[j]), torch.from_numpy(buf_d[j])
        alpha = log_alpha.exp().detach()
        with torch.no_grad():
            a2, logp2 = actor.sample(o2)
            q1t, q2t = target(o2, a2)
            y = r + gamma * (1 - d) * (torch.min(q1t, q2t) - alpha * logp2)
        q1, q2 = critic(o, a)
        loss_q = F.mse_loss(q1, y) + F.mse_loss(q2, y)
        opt_critic.zero_grad()
        loss_q.backward()
        opt_critic.step()
        a_new, logp = actor.sample(o)
        loss_pi = (alpha * logp - torch.min(*critic(o, a_new))).mean()
        opt_actor.zero_grad()
        loss_pi.backward()
        opt_actor.step()
        loss_alpha = -(log_alpha * (logp.detach() - 6.0).mean())  # target entropy -dim(A)
        opt_alpha.zero_grad()
        loss_alpha.backward()
        opt_alpha.step()
        with torch.no_grad():
            for pt, pc in zip(target.parameters(), critic.parameters()):
                pt.mul_(1 - tau).add_(tau * pc)
        updates += 1
    elapsed = time.monotonic() - t0
    print(f"trained {elapsed:.0f} s: {steps} env steps, {updates} updates, {episodes} episodes "
          f"ended {dict(sorted(outcomes.items()))}")

    model = out / "policy.safetensors"
    evade.export_actor(actor.state_dict(), model, obs_layout="rich",
                       metadata={"training_config": {"example": "examples/python/sac_torch.py",
                                                     **{k: str(v) for k, v in vars(args).items()}}})
    print(f"exported {model}")
    with torch.no_grad():  # the exported file acts as the torch actor does
        probe = torch.from_numpy(obs)
        gap = np.abs(actor.deterministic(probe).numpy() - evade.Policy(model).act(obs)).max()
    print(f"max |torch - evade| action difference on {n} observations: {gap:.2e}")

    report_path = out / "eval.json"
    cmd = [args.evade, "eval", "--controller", f"policy:{model}", "--dataset", args.dataset,
           "--seeds", "1", "--episodes", str(args.eval_episodes), "--json", str(report_path)]
    if pathlib.Path(args.evade).exists():
        print("$ " + " ".join(cmd))
        subprocess.run(cmd, check=True)
    else:  # the same report from the bindings
        print(f"{args.evade} not found: evaluating with evade.evaluate instead")
        report = evade.evaluate(f"policy:{model}", dataset=args.dataset, seeds=1,
                                episodes=args.eval_episodes)
        report_path.write_text(json.dumps(report, indent=1) + "\n")
    print(f"wrote {report_path}")


if __name__ == "__main__":
    main()
