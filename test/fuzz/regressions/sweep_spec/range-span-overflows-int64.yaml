# Stretch on/off x startingles x 3 seeds)
name: .stretch_elbow
base: ../scenarios/default.yaml
repeats: 3
axes:
  - key: interaivetestrc.h
    values: [true, false]
  - key: posture.e_deg
    range: {start: 20, stop: 3666666666666666666666666666666666666666666666666666666666666666666666666666666666666666666600, step: 30}
