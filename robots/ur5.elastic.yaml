# Joint elasticity of the UR5 (example-robot-data ur5_robot.urdf) for vdcpin.
# Units: stiffness N·m/rad, rotor_inertia kg·m² (motor side, before the gear), motor_friction
# N·m·s/rad and torque_limit N·m at the joint (after the gear). See vdcpin/elastic.py.
#
# Harmonic-drive style joints: a strain-wave gear of ratio 101 behind a frameless motor, sized by
# the URDF effort limits (150 N·m: a size-25 class gear; 28 N·m: a size-14 class gear).
# Stiffness is the order of magnitude of such a gear's low-torque stiffness, softened where the
# link side is light: the fastest spring mode, about sqrt(K (1/J + 1/M_ii)) with M_ii the
# diagonal of pinocchio.crba, stays below 400 rad/s so that the plant's RK4 at dt = 1e-4 s
# conserves energy to 1e-6 over 2 s. M_ii over postures within the joint limits: shoulder_pan
# 0.44-4.4, shoulder_lift 1.2-4.0, elbow 0.82-0.87 (0.14 effective with the other joints free),
# wrist_1 0.24-0.26, wrist_2 0.24-0.25, wrist_3 0.017 kg·m². Resulting fastest mode of the
# coupled chain: 309 rad/s at q = 0, 353 rad/s at worst.
# Gravity: Pinocchio's default [0, 0, -9.81] m/s² (the URDF's base z axis points up).
defaults:
  gear_ratio: 101            # strain-wave gear ratio of the UR joints (100:1 class)
joints:
  shoulder_pan_joint:
    stiffness: 1.5e+4        # size-25 class strain-wave gear, order 1e4 N·m/rad
    rotor_inertia: 7.0e-5    # frameless motor for 150 N·m through 101:1; J = 0.71 kg·m²
    motor_friction: 2.0      # gear + bearing viscous loss, ~2 N·m at 1 rad/s, output side
    torque_limit: 150        # URDF effort limit
  shoulder_lift_joint:
    stiffness: 1.5e+4        # same drive as shoulder_pan
    rotor_inertia: 7.0e-5    # J = 0.71 kg·m²
    motor_friction: 2.0
    torque_limit: 150        # URDF effort limit
  elbow_joint:
    stiffness: 1.0e+4        # same drive, softened: the elbow's effective inertia drops to
                             # 0.14 kg·m² with the arm stretched
    rotor_inertia: 7.0e-5    # J = 0.71 kg·m²
    motor_friction: 2.0
    torque_limit: 150        # URDF effort limit
  wrist_1_joint:
    stiffness: 2.0e+3        # size-14 class strain-wave gear, order 1e3-1e4 N·m/rad
    rotor_inertia: 1.3e-5    # small frameless motor through 101:1; J = 0.13 kg·m²
    motor_friction: 0.5      # ~0.5 N·m at 1 rad/s, output side
    torque_limit: 28         # URDF effort limit
  wrist_2_joint:
    stiffness: 2.0e+3        # same drive as wrist_1
    rotor_inertia: 1.3e-5    # J = 0.13 kg·m²
    motor_friction: 0.5
    torque_limit: 28         # URDF effort limit
  wrist_3_joint:
    stiffness: 1.0e+3        # same drive, softened: only the flange turns (M_ii = 0.017 kg·m²),
                             # sqrt(K/M_ii) = 242 rad/s
    rotor_inertia: 1.3e-5    # J = 0.13 kg·m²
    motor_friction: 0.5
    torque_limit: 28         # URDF effort limit
