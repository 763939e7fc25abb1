#!/usr/bin/env python3
"""A small study from Python: the default scenario at a few elbow angles and seeds, episodes run
side by side in threads (the C++ releases the GIL), success rate and peak force per angle.
Writes OUT/study.csv, and OUT/study.png when matplotlib is installed.

    PYTHONPATH=build/python python3 tools/python/examples/elbow_angle_study.py --out out/study
"""

import argparse
import concurrent.futures
import csv
import os

import armscye


def run(psi_deg, seed):
    keys = armscye.default_scenario_dict()
    keys["seed"] = seed
    keys["posture"] = dict(keys["posture"], elbow_angle_deg=psi_deg)
    r = armscye.Episode(armscye.scenario(keys)).run()
    return {"psi_deg": psi_deg, "seed": seed, "label": r.label,
            "whole_arm_ratio": r.metrics["whole_arm_ratio_final"],
            "peak_force_N": r.metrics["peak_force_on_arm_N"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="out/study")
    ap.add_argument("--psi", type=float, nargs="+", default=[100, 130, 160])
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 2)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    jobs = [(psi, seed) for psi in a.psi for seed in range(1, a.seeds + 1)]
    with concurrent.futures.ThreadPoolExecutor(a.workers) as pool:
        rows = list(pool.map(lambda j: run(*j), jobs))
    with open(os.path.join(a.out, "study.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)

    print(f"{'psi':>6} {'success':>8} {'peak force [N]':>15}")
    summary = []
    for psi in a.psi:
        mine = [r for r in rows if r["psi_deg"] == psi]
        rate = sum(r["label"] == "success" for r in mine) / len(mine)
        peak = max(r["peak_force_N"] for r in mine)
        summary.append((psi, rate, peak))
        print(f"{psi:6.0f} {rate:8.0%} {peak:15.2f}")

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: no plot")
        return
    fig, ax = plt.subplots(1, 2, figsize=(8, 3))
    ax[0].bar([str(int(s[0])) for s in summary], [s[1] for s in summary])
    ax[0].set(xlabel="elbow angle [deg]", ylabel="success rate", ylim=(0, 1))
    ax[1].plot([s[0] for s in summary], [s[2] for s in summary], "o-")
    ax[1].set(xlabel="elbow angle [deg]", ylabel="peak force on arm [N]")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "study.png"), dpi=120)


if __name__ == "__main__":
    main()
