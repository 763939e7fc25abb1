#!/usr/bin/python3
"""Compare armscye's GMM fit with scikit-learn's GaussianMixture on the same data.

Writes the benchmark's fit data set (8 demonstrations x 500 samples, 4-D) with gmm_bench,
fits it with `armscye-gmm fit` and with sklearn (full covariance, best of n_init), and prints
the mean log-likelihood per sample of both, evaluated by one independent formula here, and
the fit-time ratio. Passes when ours >= sklearn's - 0.01 nats/sample. Not part of CI.

  tools/compare_sklearn.py --bin BUILD_DIR [--k 8] [--n-init 5] [--seed 0]
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time

import numpy as np
from sklearn.mixture import GaussianMixture


def mean_log_likelihood(weights, means, covs, x):
    """Mean log p(x) of a full-covariance GMM, log-sum-exp over components."""
    logp = []
    for w, mu, s in zip(weights, means, covs):
        l = np.linalg.cholesky(s)
        z = np.linalg.solve(l, (x - mu).T)
        logdet = 2.0 * np.log(np.diag(l)).sum()
        logp.append(np.log(w) - 0.5 * (x.shape[1] * np.log(2 * np.pi) + logdet + (z * z).sum(0)))
    logp = np.array(logp)
    m = logp.max(0)
    return float((m + np.log(np.exp(logp - m).sum(0))).mean())


def find(bin_dir, name):
    for sub in ("", "tools", "test"):
        p = os.path.join(bin_dir, sub, name)
        if os.path.exists(p):
            return p
    sys.exit(f"compare_sklearn: {name} not found under {bin_dir}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", required=True, help="build directory (holds tools/armscye-gmm, test/gmm_bench)")
    ap.add_argument("--k", type=int, default=8)
    ap.add_argument("--n-init", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=3, help="timed runs of each fit (best kept)")
    a = ap.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        data = os.path.join(tmp, "fit.csv")
        subprocess.run([find(a.bin, "gmm_bench"), f"--write-data={data}", "--benchmark_filter=^$"],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        x = np.loadtxt(data, delimiter=",", skiprows=1)
        cols = open(data).readline().strip()

        ours_t = []
        for _ in range(a.repeats):
            t0 = time.perf_counter()
            out = subprocess.run([find(a.bin, "armscye-gmm"), "fit", "--data", data, "--columns", cols,
                                  "--k", str(a.k), "--n-init", str(a.n_init), "--seed", str(a.seed),
                                  "--out", os.path.join(tmp, "m.json")],
                                 check=True, capture_output=True, text=True).stdout
            ours_t.append(time.perf_counter() - t0)
        reported = float(re.search(r"mean log-likelihood ([-0-9.eE+]+)", out).group(1))
        m = json.load(open(os.path.join(tmp, "m.json")))
        ours = mean_log_likelihood(m["weights"], np.array(m["means"]), np.array(m["covariances"]), x)

        sk_t = []
        for _ in range(a.repeats):
            t0 = time.perf_counter()
            gm = GaussianMixture(a.k, covariance_type="full", n_init=a.n_init, reg_covar=1e-6,
                                 random_state=a.seed).fit(x)
            sk_t.append(time.perf_counter() - t0)
        sk = mean_log_likelihood(gm.weights_, gm.means_, gm.covariances_, x)

    print(f"data: {x.shape[0]} x {x.shape[1]}, K = {a.k}, n_init = {a.n_init}")
    print(f"armscye mean log-likelihood: {ours:.6f} nats/sample (tool reported {reported:.6f})")
    print(f"sklearn mean log-likelihood: {sk:.6f} nats/sample (sklearn score {gm.score(x):.6f})")
    print(f"difference (armscye - sklearn): {ours - sk:+.6f}")
    print(f"fit time, best of {a.repeats}: armscye {min(ours_t) * 1e3:.1f} ms (whole process: CSV read, "
          f"fit, JSON write), sklearn {min(sk_t) * 1e3:.1f} ms (fit only); "
          f"ratio sklearn/armscye = {min(sk_t) / min(ours_t):.2f}")
    ok = ours >= sk - 0.01
    print("PASS" if ok else "FAIL: armscye's log-likelihood is more than 0.01 nats/sample below sklearn's")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
