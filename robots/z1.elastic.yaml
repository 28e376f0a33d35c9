# Joint elasticity of the Unitree Z1 (example-robot-data z1.urdf) for vdcpin: 6 arm joints and
# the gripper joint, which is on the serial chain (load with tip="link06" to lock it).
# Units: stiffness N·m/rad, motor_inertia kg·m² (reflected through the gear), motor_friction
# N·m·s/rad, torque_limit N·m, all at the joint. See vdcpin/elastic.py.
#
# Modelled as harmonic-drive style joints sized by the URDF effort limits: 60 N·m (joint2, a
# size-17 class strain-wave gear), 30 N·m (the others, a size-14 class gear). A gear of that
# size is stiffer (order 1e3-1e4 N·m/rad) than the values below: the Z1's links are light, and
# the stiffness is chosen so that the fastest spring mode, about sqrt(K (1/J + 1/M_ii)) with
# M_ii the diagonal of pinocchio.crba, stays below about 400 rad/s for the plant's RK4 at
# dt = 1e-4 s. With the catalogue stiffness, use a smaller dt. M_ii over postures within the
# joint limits: joint1 0.004-1.3, joint2 0.11-1.3, joint3 0.13-0.31, joint4 0.016-0.054,
# joint5 0.021-0.022, joint6 0.0008-0.001, jointGripper 0.0003 kg·m². Resulting fastest mode
# of the coupled chain: 299 rad/s at q = 0, 383 rad/s for 99 % of postures, 431 rad/s at worst.
# Gravity: Pinocchio's default [0, 0, -9.81] m/s².
joints:
  joint1:
    stiffness: 5.0e+2        # size-14 class drive, softened: M_ii down to 0.004 kg·m² with the
                             # arm folded onto the base axis
    motor_inertia: 0.03      # rotor ~3e-6 kg·m² through a ~100:1 gear
    motor_friction: 0.3      # ~0.3 N·m at 1 rad/s
    torque_limit: 30         # URDF effort limit
  joint2:
    stiffness: 3.0e+3        # size-17 class drive (M_ii >= 0.11 kg·m²)
    motor_inertia: 0.05      # rotor ~5e-6 kg·m² through a ~100:1 gear
    motor_friction: 0.5      # ~0.5 N·m at 1 rad/s
    torque_limit: 60         # URDF effort limit
  joint3:
    stiffness: 7.0e+2        # size-14 class drive, softened: effective inertia 0.01 kg·m² with
                             # the elbow folded
    motor_inertia: 0.03
    motor_friction: 0.3
    torque_limit: 30         # URDF effort limit
  joint4:
    stiffness: 1.5e+2        # size-14 class drive, softened: M_ii down to 0.016 kg·m²
    motor_inertia: 0.03
    motor_friction: 0.3
    torque_limit: 30         # URDF effort limit
  joint5:
    stiffness: 2.0e+2        # size-14 class drive, softened: M_ii = 0.021 kg·m²
    motor_inertia: 0.03
    motor_friction: 0.3
    torque_limit: 30         # URDF effort limit
  joint6:
    stiffness: 4.0e+1        # size-14 class drive, softened: M_ii = 0.0008 kg·m²,
                             # sqrt(K/M_ii) = 229 rad/s
    motor_inertia: 0.03
    motor_friction: 0.3
    torque_limit: 30         # URDF effort limit
  jointGripper:
    stiffness: 1.5e+1        # gripper drive, softened: M_ii = 0.0003 kg·m², sqrt(K/M_ii) =
                             # 217 rad/s
    motor_inertia: 0.03
    motor_friction: 0.3
    torque_limit: 30         # URDF effort limit
