#!/usr/bin/env python3
"""Speed of the Python layer (not a test): run with PYTHONPATH=build/python.

1. One environment step at 20 Hz control (50 ticks of the 1 kHz loop) from Python
   (DressingEnv.step: numpy action in, observation, reward and info out) against the same steps
   run by the C++ core in one call (EnvCore.run_steps: same seed, same actions, same physics,
   the observation built too). The difference is the Python side's overhead. It is also
   measured directly: env.step on an episode that has ended does everything but the physics.
2. GMR of N queries: one batched call from numpy, the same C++ loop timed inside C++, and one
   Python call per row.

CPU time of this process (time.process_time), median of repeats: robust to other load on the
machine, which wall time is not.
"""

import argparse
import statistics
import time

import numpy as np

import armscye


def cpu(f):
    t = time.process_time()
    f()
    return time.process_time() - t


def env_step(steps, repeats):
    keys = armscye.default_scenario_dict()
    keys["limits"] = {"duration_s": 60, "start_delay_s": 0.3, "settle_max_s": 6.0}
    env = armscye.DressingEnv(keys, control_hz=20.0, policy_duration_s=50.0)
    action = np.array([0.0, 0.0, 0.001])
    py, cc = [], []
    for _ in range(repeats):
        env.reset(seed=1)
        py.append(cpu(lambda: [env.step(action) for _ in range(steps)]) / steps)
        env.reset(seed=1)
        cc.append(cpu(lambda: env._core.run_steps(steps, action)) / steps)
    # the wrapper alone: an ended episode returns at once from the core
    short = dict(keys, limits={"duration_s": 0.35, "start_delay_s": 0.3, "settle_max_s": 1.0})
    done = armscye.DressingEnv(short, control_hz=20.0)
    done.reset()
    while not done.step(action)[2]:
        pass
    n = 20000
    wrapper = cpu(lambda: [done.step(action) for _ in range(n)]) / n
    p, c = statistics.median(py), statistics.median(cc)
    print(f"env step at 20 Hz ({env._core.ticks_per_step} ticks), median of {repeats} x {steps}:")
    print(f"  Python DressingEnv.step   {p * 1e3:8.3f} ms CPU")
    print(f"  C++ EnvCore.run_steps     {c * 1e3:8.3f} ms CPU")
    print(f"  difference                {(p - c) * 1e6:8.1f} us ({100 * (p - c) / c:+.2f} %)")
    print(f"  wrapper alone (no physics){wrapper * 1e6:8.1f} us ({100 * wrapper / c:.3f} % of a step)")


def gmr(n, repeats):
    rng = np.random.default_rng(0)
    data = np.column_stack([rng.uniform(0, 1, 4000), rng.uniform(1.5, 3, 4000)])
    data = np.column_stack([data, np.sin(3 * data[:, 0]) * data[:, 1], np.cos(data[:, 0])])
    config = armscye.GmmFitConfig()
    config.k = 10
    gmm = armscye.fit_gmm(data, config).model
    x = np.column_stack([rng.uniform(0, 1, n), rng.uniform(1.5, 3, n)])
    batch = statistics.median(cpu(lambda: armscye.gmr(gmm, [0, 1], x)) for _ in range(repeats))
    loop = statistics.median(armscye._armscye._gmr_loop_seconds(gmm, [0, 1], x) for _ in range(repeats))
    m = min(n, 2000)
    rows = cpu(lambda: [armscye.gmr(gmm, [0, 1], x[i:i + 1]) for i in range(m)]) / m * n
    print(f"GMR, K = 10, 2 inputs -> 2 outputs with covariance, N = {n}, median of {repeats}:")
    print(f"  batched from numpy        {batch * 1e3:8.3f} ms ({batch / n * 1e9:6.0f} ns/query)")
    print(f"  C++ loop (timed in C++)   {loop * 1e3:8.3f} ms ({loop / n * 1e9:6.0f} ns/query)")
    print(f"  one Python call per row   {rows * 1e3:8.3f} ms ({rows / n * 1e9:6.0f} ns/query)")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--gmr-n", type=int, default=100000)
    a = ap.parse_args()
    env_step(a.steps, a.repeats)
    gmr(a.gmr_n, 5)
