# The three garments of materials.yaml with plate bending in place of Bullet's bending links:
# `bend: 0` and `bending_rigidity`, the rigidity B [N m] of the grid-free plate bending force
# (engine/sim/cloth_bending.hpp), fitted like the links to the measured bending length on the
# garment's own grid. Fabrics, measurements and sources are those of materials.yaml; only the
# Bullet parameters differ. Use it as a material file, e.g.
#   armscye-convergence --joint --materials assets/garments/materials_plate.yaml
# Calibrated by `armscye-calibrate --fabric assets/garments/materials_plate.yaml --preset NAME`
# at the scene's defaults (1250 nodes, 1/1600 s, 5 iterations). On a grid as coarse as the
# scene's the fitted B is about 2.2-2.6x the measured one: the vertex fits smear the curvature
# where it changes within a few cells (the cantilever's root), and the ratio falls towards 1 as
# the grid is refined (1.8x at 8.7 mm; test
# FabricCalibration.PlateBendingHoldsTheFabricOnFineAndCoarseGrids).
# Unlike the links, the fit holds the fabric's bending on every grid from 750 to 4000 nodes.
short_rigid_sleeve:
  fabric: woven cotton plain-weave shirting
  measured:  # KES-F: Kan & Lam, Materials 6:314 (2013)
    areal_density_kg_m2: 0.175
    emt: 0.0914
    bending_rigidity_Nm: 1.010e-5  # 0.103 gf cm^2/cm
  # Fitted at the scene's 1250 nodes (12.2 mm grid): bending length 1.79 cm (target 1.81 cm)
  # with B 2.09x the measured; EMT 18.3 % with stretch at its top (structural links alone do not
  # hold the EMT load on this grid in 5 iterations; 2.1 % at 30 N/m, inside the fabric's
  # J-curve bounds).
  stretch: 1.0
  bend: 0
  bending_rigidity: 2.109e-5
  bending_distance: 2
  damping: 0.02
  mu_static: 0.31
  mu_kinetic: 0.25
  mass: 0.0335
  margin: 0.004
long_rigid_sleeve:
  fabric: woven cotton plain-weave shirting
  measured:  # KES-F: Kan & Lam, Materials 6:314 (2013)
    areal_density_kg_m2: 0.175
    emt: 0.0914
    bending_rigidity_Nm: 1.010e-5  # 0.103 gf cm^2/cm
  # Fitted at the scene's 1250 nodes (15.6 mm grid): EMT 9.2 %, bending length 1.82 cm
  # (target 1.81 cm) with B 2.28x the measured.
  stretch: 0.8367
  bend: 0
  bending_rigidity: 2.300e-5
  bending_distance: 2
  damping: 0.02
  mu_static: 0.31
  mu_kinetic: 0.25
  mass: 0.0530
  margin: 0.004
long_soft_sleeve:
  fabric: cotton single jersey (knit)
  measured:  # KES-F: Narasimhan et al., Tekstil ve Muhendis 31(136) (2024)
    areal_density_kg_m2: 0.162
    emt: 0.0937
    bending_rigidity_Nm: 2.648e-6  # 0.027 gf cm^2/cm
  # Fitted at the scene's 1250 nodes (15.6 mm grid): EMT 9.3 %, bending length 1.19 cm
  # (target 1.19 cm) with B 2.59x the measured.
  stretch: 0.8441
  bend: 0
  bending_rigidity: 6.868e-6
  bending_distance: 2
  damping: 0.03
  mu_static: 0.31
  mu_kinetic: 0.25
  mass: 0.0491
  margin: 0.004
