# Stretch on/off x starting elbow angle: does the interactive robot's stretch rescue bent arms?
# jobs: 24 (2 x 4 angles x 3 seeds)
name: stretch_elbow
base: ../scenarios/default.yaml
repeats: 3
axes:
  - key: interactive.stretch
    values: [true, false]
  - key: posture.elbow_angle_deg
    range: {start: 60, stop: 150, step: 30}
