# Joint elasticity of the paper's 2-DoF arm: Liu, Li, Wang (2018), Table 2.
# I is the rotor inertia reflected through the gear (paper: rotor inertia x ratio^2).
robot: paper_2dof
# Horizontal plane of motion: gravity along the joint axes, so no gravity torque on the links.
# This is the reading that reproduces the paper's Table 4 torques (see README).
# For the vertical plane use: gravity: [0.0, -9.81, 0.0]
gravity: [0.0, 0.0, -9.81]
joints:
  joint1:
    stiffness: 10000.0     # k_1^f, N·m/rad
    motor_inertia: 2.0     # I_1, kg·m²
    motor_friction: 1.0    # f_1, N·m·s/rad
  joint2:
    stiffness: 10000.0     # k_2^f, N·m/rad
    motor_inertia: 0.5     # I_2, kg·m²
    motor_friction: 0.5    # f_2, N·m·s/rad
