# Base scenario of the demonstration search (armscye-demos): the mannequin arm held still, as in
# the paper's kinesthetic teaching, no stretch; the search replaces the elbow angle and knots.
format_version: 1
seed: 1
arm: {preset: mannequin}
posture: {elbow_angle_deg: 100, upper_arm_yaw_deg: -30}
human: {mode: static}
interactive: {stretch: false}
garment: {preset: long_rigid_sleeve}
policy:
  type: knot-path
  knots: {s: [0], delta_l_m: [0], delta_theta_deg: [0]}
limits: {duration_s: 14, start_delay_s: 0.3, settle_max_s: 6.0}
