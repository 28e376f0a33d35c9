# Joint elasticity of the Franka Emika Panda (example-robot-data panda.urdf) for vdcpin: the 7
# arm joints. load_robot("panda") ends the chain at panda_hand, so the finger joints are locked.
# Units: stiffness N·m/rad, motor_inertia kg·m² (reflected through the gear), motor_friction
# N·m·s/rad, torque_limit N·m, all at the joint. See vdcpin/elastic.py.
#
# Harmonic-drive style joints sized by the URDF effort limits: 87 N·m (joints 1-4, a size-17/20
# class strain-wave gear), 12 N·m (joints 5-7, a size-11/14 class gear), each with a joint
# torque sensor in series, which lowers the stiffness below the gear's catalogue figure.
# Stiffness is further chosen so that the fastest spring mode, about sqrt(K (1/J + 1/M_ii))
# with M_ii the diagonal of pinocchio.crba, stays below 400 rad/s for the plant's RK4 at
# dt = 1e-4 s. M_ii over postures within the joint limits: joint1 0.10-3.7, joint2 0.53-3.7,
# joint3 0.07-1.5, joint4 0.63-1.04, joint5 0.025-0.059, joint6 0.052-0.055, joint7
# 0.0067 kg·m². Resulting fastest mode of the coupled chain: 265 rad/s at the ready pose
# (0, -pi/4, 0, -3pi/4, 0, pi/2, pi/4), 384 rad/s at q = 0, 404 rad/s at worst (joints 1, 3
# and 5 aligned: the links between them counter-rotate on their springs).
# Gravity: Pinocchio's default [0, 0, -9.81] m/s².
joints:
  panda_joint1:
    stiffness: 2.0e+3        # 87 N·m drive with torque sensor, order 1e3-1e4 N·m/rad; low end
                             # because links 1-2 are light about the axis aligned with joint 3
    motor_inertia: 0.4       # rotor ~4e-5 kg·m² through a ~100:1 gear
    motor_friction: 1.0      # gear viscous loss, ~1 N·m at 1 rad/s
    torque_limit: 87         # URDF effort limit
  panda_joint2:
    stiffness: 6.0e+3        # same drive; stiffer: it carries the whole arm (M_ii >= 0.53)
    motor_inertia: 0.4
    motor_friction: 1.0
    torque_limit: 87         # URDF effort limit
  panda_joint3:
    stiffness: 2.0e+3        # same drive; low end as joint1 (M_ii down to 0.07 kg·m²)
    motor_inertia: 0.4
    motor_friction: 1.0
    torque_limit: 87         # URDF effort limit
  panda_joint4:
    stiffness: 4.0e+3        # same drive (M_ii >= 0.63 kg·m²)
    motor_inertia: 0.4
    motor_friction: 1.0
    torque_limit: 87         # URDF effort limit
  panda_joint5:
    stiffness: 8.0e+2        # 12 N·m drive with torque sensor, order 1e3 N·m/rad
                             # (M_ii down to 0.025 kg·m²)
    motor_inertia: 0.05      # rotor ~5e-6 kg·m² through a ~100:1 gear
    motor_friction: 0.2      # ~0.2 N·m at 1 rad/s
    torque_limit: 12         # URDF effort limit
  panda_joint6:
    stiffness: 1.0e+3        # same drive as joint5 (M_ii = 0.052 kg·m²)
    motor_inertia: 0.05
    motor_friction: 0.2
    torque_limit: 12         # URDF effort limit
  panda_joint7:
    stiffness: 4.0e+2        # same drive, softened: only the hand turns (M_ii = 0.0067 kg·m²),
                             # sqrt(K/M_ii) = 245 rad/s
    motor_inertia: 0.05
    motor_friction: 0.2
    torque_limit: 12         # URDF effort limit
