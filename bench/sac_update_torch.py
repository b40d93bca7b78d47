#!/usr/bin/python3
"""PyTorch reference for BM_SacUpdate: one SB3-style SAC gradient update (batch 256, obs 20,
act 6, 512/256 networks, replay sampling included), single thread, float32.

Mirrors stable_baselines3.sac.SAC.train(): entropy step, critic step, actor step (autograd
computes the critic weight gradients there too, as SB3 does), Polyak update.
Usage: /usr/bin/python3 bench/sac_update_torch.py [--iters 200]   (Debian's python3-torch)
Prints the median time per update in ms.
"""
import argparse
import statistics
import time

import torch
import torch.nn as nn
import torch.nn.functional as F


def mlp(sizes, last_relu):
    layers = []
    for i in range(len(sizes) - 1):
        layers.append(nn.Linear(sizes[i], sizes[i + 1]))
        if i + 2 < len(sizes) or last_relu:
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--iters", type=int, default=200)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    obs_dim, act_dim, batch = 20, 6, 256
    latent = mlp([obs_dim, 512, 256], True)
    mu, log_std = nn.Linear(256, act_dim), nn.Linear(256, act_dim)
    q1, q2 = mlp([obs_dim + act_dim, 512, 256, 1], False), mlp([obs_dim + act_dim, 512, 256, 1], False)
    q1_t, q2_t = mlp([obs_dim + act_dim, 512, 256, 1], False), mlp([obs_dim + act_dim, 512, 256, 1], False)
    q1_t.load_state_dict(q1.state_dict())
    q2_t.load_state_dict(q2.state_dict())
    log_alpha = torch.zeros(1, requires_grad=True)
    actor_params = list(latent.parameters()) + list(mu.parameters()) + list(log_std.parameters())
    critic_params = list(q1.parameters()) + list(q2.parameters())
    actor_opt = torch.optim.Adam(actor_params, lr=3e-4)
    critic_opt = torch.optim.Adam(critic_params, lr=3e-4)
    alpha_opt = torch.optim.Adam([log_alpha], lr=3e-4)
    n = 100000
    buf_obs, buf_next = torch.randn(n, obs_dim), torch.randn(n, obs_dim)
    buf_act, buf_rew = torch.rand(n, act_dim) * 2 - 1, torch.randn(n, 1)
    buf_done = (torch.arange(n) % 97 == 0).float().unsqueeze(1)

    def action_log_prob(obs):
        h = latent(obs)
        m, ls = mu(h), torch.clamp(log_std(h), -20, 2)
        std = ls.exp()
        u = m + std * torch.randn_like(m)
        a = torch.tanh(u)
        logp = torch.distributions.Normal(m, std).log_prob(u).sum(1) - torch.log(1 - a**2 + 1e-6).sum(1)
        return a, logp.unsqueeze(1)

    def update():
        idx = torch.randint(0, n, (batch,))
        obs, act, nxt, rew, done = buf_obs[idx], buf_act[idx], buf_next[idx], buf_rew[idx], buf_done[idx]
        a_pi, logp = action_log_prob(obs)
        alpha = log_alpha.detach().exp()
        alpha_loss = -(log_alpha * (logp + -6.0).detach()).mean()
        alpha_opt.zero_grad()
        alpha_loss.backward()
        alpha_opt.step()
        with torch.no_grad():
            na, nlogp = action_log_prob(nxt)
            x = torch.cat([nxt, na], 1)
            tq = torch.min(q1_t(x), q2_t(x)) - alpha * nlogp
            y = rew + (1 - done) * 0.99 * tq
        x = torch.cat([obs, act], 1)
        critic_loss = 0.5 * (F.mse_loss(q1(x), y) + F.mse_loss(q2(x), y))
        critic_opt.zero_grad()
        critic_loss.backward()
        critic_opt.step()
        x = torch.cat([obs, a_pi], 1)
        actor_loss = (alpha * logp - torch.min(q1(x), q2(x))).mean()
        actor_opt.zero_grad()
        actor_loss.backward()
        actor_opt.step()
        with torch.no_grad():
            for p, tp in zip(critic_params, list(q1_t.parameters()) + list(q2_t.parameters())):
                tp.mul_(0.995).add_(p, alpha=0.005)

    for _ in range(20):
        update()
    times, cpu = [], []
    for _ in range(args.iters):
        t0, c0 = time.perf_counter(), time.process_time()
        update()
        times.append((time.perf_counter() - t0) * 1e3)
        cpu.append((time.process_time() - c0) * 1e3)
    print(
        f"torch {torch.__version__}, {args.threads} thread(s): median {statistics.median(times):.2f} ms "
        f"(cpu {statistics.median(cpu):.2f} ms) per SAC update"
    )


if __name__ == "__main__":
    main()
