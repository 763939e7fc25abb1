# The main job: the mannequin arm at a 100 deg elbow, compliant, stretched by the interactive
# robot with the optimal stretch controller; the dressing robot follows the dressing-coordinate
# policy learned from the shipped demonstrations, on the *estimated* posture; long rigid sleeve.
format_version: 1
seed: 1
arm: {preset: mannequin}
posture: {elbow_angle_deg: 100, upper_arm_yaw_deg: -30, upper_arm_pitch_deg: 0}
human: {mode: compliant, support_fraction: 0.8}
interactive: {stretch: true, k_x: 200}
garment: {preset: long_rigid_sleeve, nodes: 1250}
grasp: {mu: 0.3, grip_force_N: 70}
estimator: {source: estimated, q_weights: paper}
policy: {type: dressing-coordinate, file: ../policies/dressing_coordinate.json}
noise: {calibration_translation_m: 0.0, calibration_rotation_deg: 0.0, hand_position_m: 0.0}
limits: {duration_s: 20, start_delay_s: 0.3, settle_max_s: 6.0}
