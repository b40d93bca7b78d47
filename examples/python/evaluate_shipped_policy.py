#!/usr/bin/env python3
"""Evaluates the shipped policy from Python: one episode stepped by hand through evade.ReachEnv,
then the benchmark protocol through evade.evaluate (the report of `evade eval --json`).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/evaluate_shipped_policy.py \
        [--model models/policy.safetensors] [--dataset combined] [--seeds 2] [--episodes 100]
"""

import argparse
import pathlib

import evade

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--model", default=str(ROOT / "models" / "policy.safetensors"))
    p.add_argument("--dataset", default="combined")
    p.add_argument("--seeds", type=int, default=2)
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--threads", type=int, default=2)
    args = p.parse_args()

    policy = evade.Policy(args.model)
    print(f"{policy}: {policy.metadata['hidden']} hidden, layout {policy.obs_layout}")

    # One episode by hand: episode 0 of the first evaluation seed, as `evade eval` runs it.
    env = evade.ReachEnv(dataset=args.dataset, obs_layout=policy.obs_layout)
    obs, info = env.reset(seed=evade.eval_seed_base, options={"episode": 0})
    total = 0.0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy.act(obs))
        total += reward
        if terminated or truncated:
            break
    print(f"episode 0 of seed {evade.eval_seed_base}: {info['outcome']} after {info['steps']} "
          f"steps, return {total:.1f}, min clearance {info['clearance']:.3f} m")

    report = evade.evaluate(policy, dataset=args.dataset, seeds=args.seeds,
                            episodes=args.episodes, threads=args.threads)
    s = report["summary"]
    print(f"{args.dataset}, {args.seeds} seeds x {args.episodes} episodes: success "
          f"{s['success']['mean']:.1f} %, collision {s['collision']['mean']:.1f} %, failure "
          f"{s['failure']['mean']:.1f} %, mean length {s['episode_length']['mean']:.0f} steps")


if __name__ == "__main__":
    main()
