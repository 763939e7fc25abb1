# The boundary elbow angle psi*: from which starting elbow angle is the arm dressed as reliably
# without the interactive robot's stretch as with it? Stretch on/off x elbow angle, calibration
# noise (5 mm, 1 deg) making the seeds differ; the default garment and arm.
# jobs: 28 (2 x 7 angles x 2 seeds)
name: boundary_angle
base: ../scenarios/default.yaml
repeats: 2
fixed: {noise.calibration_translation_m: 0.005, noise.calibration_rotation_deg: 1.0}
axes:
  - key: interactive.stretch
    values: [true, false]
  - key: posture.elbow_angle_deg
    range: {start: 60, stop: 150, step: 15}
