# Policy of the dressing robot (dressing coordinate vs TP-GMM), compliant and non-compliant human.
# jobs: 12 (2 policies x 2 modes x 3 seeds)
name: policy
base: ../scenarios/default.yaml
repeats: 3
axes:
  - key: policy.type
    values: [dressing-coordinate, tpgmm]
  - key: human.mode
    values: [compliant, non_compliant]
