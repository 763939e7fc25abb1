# Garment: short and long rigid sleeves, long soft sleeve.
# jobs: 9 (3 garments x 3 seeds)
name: garment
base: ../scenarios/default.yaml
repeats: 3
axes:
  - key: garment.preset
    values: [short_rigid_sleeve, long_rigid_sleeve, long_soft_sleeve]
