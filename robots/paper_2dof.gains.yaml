# VDC gains of the paper's 2-DoF arm: Liu, Li, Wang (2018), Table 3.
# Reading of the table's garbled cells:
# - rho: the table prints rho_Bi1 = rho_Bi2 = rho_Bi3 = 50 for the first three of its 13
#   parameters; every adaptation rate is taken as 50 (vdcpin uses 10 parameters per link).
# - t_s^+: not printed; taken as +500, the mirror of t_s^- = -500.
# - the stray 0.5 under k_phi: the only gain of law (18) the table does not otherwise give is
#   k_tau, so k_tau = 0.5 for both joints.
# - K_B: "all diagonal entries of K_Bi take k_Bi" (section 6).
robot: paper_2dof
links:
  defaults: {rho: 50.0}
  link1: {k_B: 30.0}
  link2: {k_B: 20.0}
parameter_bounds: {lower_ratio: 0.6, upper_ratio: 1.8}
joints:
  defaults: {t_s_lower: -500.0, t_s_upper: 500.0, k_tau: 0.5}
  joint1: {lambda: 20.0, k_p: 350.0, k_I: 2000.0, lambda_q: 0.8, lambda_phi: 20.0,
           lambda_tau: 0.005, k_phi: 200.0}
  joint2: {lambda: 20.0, k_p: 200.0, k_I: 2000.0, lambda_q: 0.5, lambda_phi: 10.0,
           lambda_tau: 0.005, k_phi: 100.0}
