"""Checks an episode folder's geometry_*.npy with numpy (run by geometry_numpy_test.sh)."""
import csv
import sys

import numpy as np

d = sys.argv[1]
t = np.load(f"{d}/geometry_t.npy")
nodes = np.load(f"{d}/geometry_nodes.npy")
skel = np.load(f"{d}/geometry_skeleton.npy")
ring = np.load(f"{d}/geometry_ring.npy")
tri = np.load(f"{d}/geometry_triangles.npy")

T, N = nodes.shape[0], nodes.shape[1]
assert t.dtype == np.float64 and t.shape == (T,), t.shape
assert nodes.dtype == np.float32 and nodes.shape == (T, N, 3) and N > 0, nodes.shape
assert skel.dtype == np.float64 and skel.shape == (T, 6, 3), skel.shape
assert ring.dtype == np.int32 and ring.ndim == 1 and ring.size > 3, ring.shape
assert tri.dtype == np.int32 and tri.ndim == 2 and tri.shape[1] == 3, tri.shape
assert 0 <= ring.min() and ring.max() < N and 0 <= tri.min() and tri.max() < N
assert np.isfinite(nodes).all() and np.isfinite(skel).all()

# one geometry sample per time-series row: the same times, the same estimated elbow
with open(f"{d}/timeseries.csv") as f:
    rows = list(csv.DictReader(f))
assert len(rows) == T, (len(rows), T)
assert np.array_equal(t, [float(r["t_s"]) for r in rows])
est = np.array([[float(r[f"elbow_est_{c}_m"]) for c in "xyz"] for r in rows])
assert np.array_equal(skel[:, 4], est)
elbow = np.array([[float(r[f"elbow_{c}_m"]) for c in "xyz"] for r in rows])
assert np.array_equal(skel[:, 1], elbow)
# the true shoulder and hand of the time series are the skeleton's; each force vector's norm is
# the magnitude column beside it (force_on_arm_N; pull_N is the filtered pull, not |pull_xyz|)
for i, joint in ((0, "shoulder"), (2, "hand")):
    col = np.array([[float(r[f"{joint}_{c}_m"]) for c in "xyz"] for r in rows])
    assert np.array_equal(skel[:, i], col), joint
arm = np.array([[float(r[f"force_on_arm_{c}_N"]) for c in "xyz"] for r in rows])
assert np.allclose(np.linalg.norm(arm, axis=1), [float(r["force_on_arm_N"]) for r in rows],
                   rtol=1e-12, atol=1e-12)
pull = np.array([[float(r[f"pull_{c}_N"]) for c in "xyz"] for r in rows])
assert np.isfinite(pull).all() and np.abs(pull).max() > 0.0

# the README's snippet: the ring centroid's distance to the shoulder over time
dist = np.linalg.norm(nodes[:, ring].mean(axis=1) - skel[:, 0], axis=1)
assert dist[-1] < dist[0], (dist[0], dist[-1])  # the default episode dresses the arm
print(f"geometry: T={T} N={N} ring={ring.size} triangles={tri.shape[0]}; "
      f"ring centroid to shoulder {dist[0]:.3f} -> {dist[-1]:.3f} m")
