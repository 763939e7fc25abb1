# A person who moves (beyond the paper): a shoulder that drifts forward along the stretch
# direction (3 or 6 cm, a minimum-jerk ramp over 3 s from 0.5 s), one that sways sideways (2 cm,
# 4 s period), or an elbow that resists the stretch (+2 N m of flexion from 0.5 s), against the
# still person; the paper's estimator (fixed shoulder) or the free shoulder with its default step
# weight (2e5 /m^2) or a 100 times cheaper one; calibration noise (5 mm, 1 deg) making the seeds
# differ. Findings: "A person who moves: full episodes".
# jobs: 30 (5 motions x 3 estimators x 2 seeds)
name: moving_person
base: ../scenarios/default.yaml
repeats: 2
fixed: {noise.calibration_translation_m: 0.005, noise.calibration_rotation_deg: 1.0,
        human.shoulder_motion.ramp_start_s: 0.5, human.shoulder_motion.ramp_duration_s: 3.0,
        human.shoulder_motion.sway_period_s: 4.0, human.elbow_torque.start_s: 0.5,
        human.elbow_torque.ramp_s: 1.0}
axes:
  - zip:  # still, forward 3 cm, forward 6 cm (along shoulder -> hand), sideways sway, resisting elbow
      - {key: human.shoulder_motion.ramp_x_m, values: [0, 0.0294, 0.0589, 0, 0]}
      - {key: human.shoulder_motion.ramp_y_m, values: [0, 0.0058, 0.0115, 0, 0]}
      - {key: human.shoulder_motion.sway_y_m, values: [0, 0, 0, 0.02, 0]}
      - {key: human.elbow_torque.torque_Nm, values: [0, 0, 0, 0, 2.0]}
  - zip:  # the paper's, the free shoulder, the free shoulder 100 times cheaper
      - {key: estimator.free_shoulder, values: [false, true, true]}
      - {key: estimator.shoulder_weight_per_m2, values: [2e5, 2e5, 2e3]}
