shirt:
  fabric: cotton shirting
  measured: {areal_density_kg_m2: 0.175, emt: 0.0914, bending_rigidity_Nm: 1.0e-5}
  stretch: 0.75
