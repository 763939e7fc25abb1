# The three garment presets of materials.yaml with long-range attachments: `tether_strain`, each
# fabric's measured EMT (its KES-FB1 extension at 500 gf/cm), caps how far any node may end a
# step from the gripper along a straight line, against its distance over the rest cloth
# (engine/sim/cloth_world.hpp, "Tethers"). Everything else is materials.yaml's: the tethers act
# only from a grasp, so the standard virtual tests (a clamped strip) and their fit are unchanged.
# Used by the convergence study (`armscye-convergence --joint --materials` this file; README,
# "Convergence in the discretisation"). Keys as in materials.yaml, plus
#   tether_strain     long-range attachments' strain bound [-], [0, 1]; 0 = none
# Cloth materials of the three garments of the paper's interactive dressing study: each is a real
# fabric, its measured properties (`measured`, physical units, primary source beside them) and the
# Bullet classic-soft-body parameters that reproduce them in the standard virtual tests
# (engine/sim/material_response.hpp, `armscye-calibrate --fabric`; see engine/sim/garment_material.hpp).
# Keys left out keep the defaults.
#   stretch           kLST of the mesh edges, (0, 1]
#   bend              kLST of the bending links, [0, 1] (0 = none)
#   bending_distance  bending links join nodes this many edges apart, 2..4
#   tether_strain     long-range attachments' strain bound, [0, 1]; 0 = none (these presets;
#                     materials_tethers.yaml caps each at its fabric's EMT)
#   damping           velocity fraction removed per 1/400 s, [0, 1) (Bullet's kDP at that
#                     step; at another step the same decay per second)
#   mu_static         Coulomb static friction of the cloth on skin, [0, 5]
#   mu_kinetic        Coulomb kinetic friction, [0, mu_static]
#                     (0.31 / 0.25: cotton on dorsal forearm skin, Temel, Johnson, Lloyd,
#                     Tribology Letters 70, 2022; measured in the twin by ClothFriction.*)
#   mass              total garment mass [kg] = areal density x the generated mesh's area
#                     (sleeve and its 10 cm shirt body) at the scene's 1250 nodes. The garments
#                     are the sleeves of a men's dress shirt of neck size 15 after the 1950s U.S.
#                     Department of Commerce commercial standard (as summarised by sizes.com,
#                     "men's shirts"): armhole 20.5 in, sleeve 15.75 in around at the biceps
#                     line; long sleeves 0.584 m, short 0.25 m (engine/sim/garment_mesh.hpp):
#                     0.303 m^2 of cloth long, 0.192 m^2 short
#   margin            collision margin / half thickness [m]
#   fabric            what the fabric is
#   measured          areal_density_kg_m2 [kg/m^2]; emt: KES-FB1 extension at 500 gf/cm
#                     (490.3 N/m), fraction; bending_rigidity_Nm: B per unit width [N m]
#                     (1 gf cm^2/cm = 9.807e-5 N m)
# Calibrated by `armscye-calibrate --fabric assets/garments/materials.yaml --preset NAME
# --nodes 1250` at the scene's defaults: 1250-node generated garments (grid 15.6 mm long,
# 12.2 mm short), cloth step 1/1600 s, 5 position iterations (the convergence study's pick).
# Bullet's parameters are not material constants: the same numbers give another fabric at
# another node count, step or iteration count, and on a longer strip. What they reach, against
# the measurements (the test FabricPresets.PresetsMeetTheirFabrics asserts it):
#   - areal density exact; KES strip (20 cm wide, 5 cm gauge) EMT within 20 %; bending length
#     within 30 % (the cantilever's overhang in whole grid cells, interpolated between them);
#   - the low loads of dressing (3-30 N/m) on the KES strip lie between the secant to the EMT
#     point and EMT, as a J-shaped curve must;
#   - over a sleeve's length (0.5 m strip) the Gauss-Seidel links converge less than on the KES
#     strip: 10 N/m (3 N over a flat sleeve) stretches it 1.8-2.1 %, inside the band. At 1/400 s
#     and 10 iterations it was 12-14 %, more than the fabric stretches at its EMT load;
#   - NOT reached: the short sleeve's finer grid at stretch 1, Bullet's top, is 17.1 % at the
#     EMT load against 9.14 % (1.9x; 11.7 % at 1/400 s and 10 iterations), and the jersey's
#     bending length is 14.3 mm against 11.9 mm (+20 %, the fit's smallest bend above 0).
#   - materials_tethers.yaml caps the stretch from the grasp at each fabric's EMT (long-range
#     attachments; README, "Convergence in the discretisation").
short_rigid_sleeve:
  fabric: woven cotton plain-weave shirting
  measured:  # KES-F: Kan & Lam, Materials 6:314 (2013)
    areal_density_kg_m2: 0.175
    emt: 0.0914
    bending_rigidity_Nm: 1.010e-5  # 0.103 gf cm^2/cm
  # Calibrated at the scene's 1250 nodes (12.2 mm grid): EMT 17.1 % with stretch at its top
  # (the finer short sleeve is softer than the fabric, 87 % over its EMT), bending length
  # 1.83 cm (target 1.81 cm).
  stretch: 1.0
  bend: 0.0391
  bending_distance: 2
  damping: 0.02
  mu_static: 0.31
  mu_kinetic: 0.25
  mass: 0.0335
  margin: 0.004
  tether_strain: 0.0914  # = measured emt
long_rigid_sleeve:
  fabric: woven cotton plain-weave shirting
  measured:  # KES-F: Kan & Lam, Materials 6:314 (2013)
    areal_density_kg_m2: 0.175
    emt: 0.0914
    bending_rigidity_Nm: 1.010e-5  # 0.103 gf cm^2/cm
  # Calibrated at the scene's 1250 nodes (15.6 mm grid): EMT 9.2 %, bending length 1.89 cm
  # (target 1.81 cm).
  stretch: 0.8293
  bend: 0.0156
  bending_distance: 2
  damping: 0.02
  mu_static: 0.31
  mu_kinetic: 0.25
  mass: 0.0530
  margin: 0.004
  tether_strain: 0.0914  # = measured emt
long_soft_sleeve:
  fabric: cotton single jersey (knit)
  measured:  # KES-F: Narasimhan et al., Tekstil ve Muhendis 31(136) (2024)
    areal_density_kg_m2: 0.162
    emt: 0.0937
    bending_rigidity_Nm: 2.648e-6  # 0.027 gf cm^2/cm
  # Calibrated at the scene's 1250 nodes (15.6 mm grid), 1/1600 s, 5 iterations: EMT 9.5 %,
  # bending length 1.43 cm (target 1.19 cm): bend 1/128, the fit's smallest step above 0, is
  # still too stiff on this grid at this step (at 1/400 s and 10 iterations bend 0.039 gave
  # 1.20 cm). Half the shirting's bend.
  stretch: 0.8367
  bend: 0.0078
  bending_distance: 2
  damping: 0.03
  mu_static: 0.31
  mu_kinetic: 0.25
  mass: 0.0491
  margin: 0.004
  tether_strain: 0.0937  # = measured emt
