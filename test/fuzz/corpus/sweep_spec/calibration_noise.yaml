# Calibration noise between the robots' bases: translation and rotation grow together (zipped),
# crossed with estimated vs ground-truth posture.
# jobs: 24 (4 noise levels x 2 sources x 3 seeds)
name: calibration_noise
base: ../scenarios/default.yaml
repeats: 3
axes:
  - zip:
      - key: noise.calibration_translation_m
        values: [0.0, 0.005, 0.01, 0.02]
      - key: noise.calibration_rotation_deg
        values: [0.0, 1.0, 2.0, 4.0]
  - key: estimator.source
    values: [estimated, ground_truth]
