# Weights Q of the posture estimator: the paper's value, identity, fitted to a stretch.
# jobs: 15 (3 weightings x 5 seeds)
name: q_weights
base: ../scenarios/default.yaml
repeats: 5
fixed: {estimator.source: estimated}
axes:
  - key: estimator.q_weights
    values: [paper, identity, fitted]
