# Stiffness k_x of the stretch controller [N/m], with the stretch on.
# jobs: 15 (5 stiffnesses x 3 seeds)
name: k_x
base: ../scenarios/default.yaml
repeats: 3
fixed: {interactive.stretch: true}
axes:
  - key: interactive.k_x
    values: [50, 100, 200, 400, 800]
