# Friction: garment material friction crossed with the grasp's friction coefficient.
# jobs: 16 (4 x 2 x 2 seeds)
name: friction
base: ../scenarios/default.yaml
repeats: 2
axes:
  - key: material.friction
    range: {start: 0.2, stop: 0.8, step: 0.2}
  - key: grasp.mu
    values: [0.2, 0.4]
