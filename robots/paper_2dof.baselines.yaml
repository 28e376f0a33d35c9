# Baseline gains of the paper's 2-DoF arm. ct-pd: eq. (60) with the paper's gains (section 6).
# ct-pd-stable, ct and pd-gravity use the ct-pd gains unless given their own block.
robot: paper_2dof
ct-pd:
  K_p: [1900.0, 500.0]
  K_v: [500.0, 150.0]
  K_d: [110.0, 110.0]
