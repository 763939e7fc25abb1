# Explicit coordination at the elbow: the dressing robot waits before the elbow until the
# estimated elbow angle reaches psi* (90 deg: from there the arm was dressed without the stretch
# as reliably as with it, assets/sweeps/boundary_angle.yaml), the stretch settles or 5 s pass,
# against no gate (0), over bent starting arms, calibration noise (5 mm, 1 deg) making the
# seeds differ.
# jobs: 30 (2 x 5 angles x 3 seeds)
name: coordination
base: ../scenarios/default.yaml
repeats: 3
fixed: {noise.calibration_translation_m: 0.005, noise.calibration_rotation_deg: 1.0}
axes:
  - key: coordination.psi_open_deg
    values: [0, 90]
  - key: posture.elbow_angle_deg
    values: [60, 70, 80, 90, 100]
