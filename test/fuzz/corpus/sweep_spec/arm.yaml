# Arm: the mannequin and two human arm presets.
# jobs: 9 (3 arms x 3 seeds)
name: arm
base: ../scenarios/default.yaml
repeats: 3
axes:
  - key: arm.preset
    values: [mannequin, human1, human2]
