# Estimated vs ground-truth posture fed to the policy, over starting elbow angles.
# jobs: 18 (2 sources x 3 angles x 3 seeds)
name: estimator_source
base: ../scenarios/default.yaml
repeats: 3
axes:
  - key: estimator.source
    values: [estimated, ground_truth]
  - key: posture.elbow_angle_deg
    values: [60, 100, 140]
