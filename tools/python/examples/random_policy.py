#!/usr/bin/env python3
"""The learning environment's loop with a random policy (the shape a Gymnasium agent uses).

    PYTHONPATH=build/python python3 tools/python/examples/random_policy.py
"""

import numpy as np

import armscye

env = armscye.DressingEnv(control_hz=20.0, action="dressing_coordinate", policy_duration_s=6.0)
rng = np.random.default_rng(0)
for episode in range(2):
    obs, info = env.reset(seed=episode)
    total = 0.0
    while True:
        # mostly up the arm: a bias on ds, noise on everything
        action = env.sample_action(rng) * 0.5 + np.array([0.01, 0.0, 0.0])
        obs, reward, terminated, truncated, info = env.step(action)
        total += reward
        if terminated or truncated:
            break
    print(f"episode {episode}: {info['label']} at t = {info['t']:.2f} s, return {total:.3f}, "
          f"progress {info['progress']:.2f}")
