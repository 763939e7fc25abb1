# Cloth solver settings: Bullet's classic cloth acts per step and per position iteration, so the
# outcome of an episode depends on them (README, "What the twin finds"): here with the one preset
# material at every setting. Rerun this before trusting a success rate at one setting; to compare
# settings, give each the material armscye-calibrate finds for it.
# jobs: 12 (4 steps x 3 iteration counts; the main job has no noise, so one seed)
name: cloth_solver
base: ../scenarios/default.yaml
repeats: 1
axes:
  - key: cloth.dt_s
    values: [0.001, 0.0025, 0.0033333333333333335, 0.004]
  - key: cloth.iterations
    values: [6, 10, 20]
