# lwr7: the project's default robot, a 7-joint DLR LWR III / KUKA LWR 4 class arm with elastic
# joints (Harmonic Drive gear + link-side torque sensor in every joint). Kinematics and rigid-body
# data: lwr7.urdf. Per joint: the flexible-joint model of Albu-Schaeffer, Ott, Hirzinger, "A
# Passivity Based Cartesian Impedance Controller for Flexible Joint Robots, Part II" (ICRA 2004),
# "the paper" below: B theta'' + tau = tau_m - tau_f, tau = K (theta - q) + D (theta' - q'),
# all reflected to the link side.
#
# Honesty note: the ratings (torque, speed, ranges) are published LWR 4 data; the stiffnesses are
# of the order published for the DLR LWR III / KUKA LWR 4, but the exact per-joint numbers here are
# estimates. Rotor inertias, damping, friction, encoder and torque-sensor figures are estimates
# chosen to be physically consistent (see each comment); none of them is a measured value.
#
# Derived rules used throughout (estimates, stated once):
# - B = J_rotor * N^2 (rotor inertia reflected through the gear).
# - D = 2 * 0.05 * sqrt(K * B): 5 % structural damping ratio of the motor-on-spring mode, typical
#   of Harmonic Drive joints (a few percent).
# - B_theta = B / 2: torque feedback gain a = B / B_theta = 2. Measured in the closed-loop
#   simulation (flexctl sim, 1 kHz node with one cycle of transport delay, 3 kHz joints): a = 4
#   and a = 3 go unstable, because the node's joint-space damping J^T D_x J acting on the scaled
#   motor inertia B_theta reaches a bandwidth D / B_theta (~900 1/s on joint 2 at a = 4) that
#   the ~2 ms of delay (transport, hold, velocity filter) cannot carry; a = 2 is stable. The
#   paper's robot reports about 3x less Cartesian mass in z with its torque feedback; a larger a
#   needs a shorter delay.
# - K_s = D: controller (13) of the paper; then (D - a K_s) / K = -D / K, about 1 ms.
# - motor_torque_limit = 1.5 x rated joint torque: headroom above the rated torque for the
#   transient term a (u - tau) of the inner loop; of the order of the repeated peak torque of a
#   Harmonic Drive of the same size.
# - torque sensor: 16-bit ADC over an assumed symmetric sensor range (+-300 Nm joints 1-2,
#   +-200 Nm joints 3-5, +-80 Nm joints 6-7), resolution = range / 65536.
# - Coulomb friction (motor and gear, before the torque sensor): 0.3-1 Nm at the link side, the
#   order identified on a torque-sensing Harmonic Drive arm of this class (Franka Emika Panda,
#   Gaz et al., IEEE RA-L 2019: 0.3-1.3 Nm per joint) and consistent with the paper's fig. 6, where
#   the hysteresis at 800 N/m is the commanded damping's, not friction's. Eq. (17) divides it by
#   a = 2 at the link. With 4x these values (2-2.6 % of the rating, an unassisted Harmonic Drive)
#   a 20 N push at 800 N/m leaves the tip stuck ~10 mm off its rest point.
# - encoder: 4096 counts per motor revolution (12 bit, estimate; the LWR III has motor-side
#   position sensing, the count is not from a data sheet): link-side step 2 pi / (4096 N) =
#   9.6 urad (N = 160) or 15.3 urad (N = 100).
robot:
  name: lwr7
  urdf: lwr7.urdf
  base_link: lwr_base
  tip_link: lwr_tcp
  joint_rate_hz: 3000      # DLR LWR III joint torque loop runs at 3 kHz (as in the paper's robot)
  node_rate_hz: 1000       # 1 kHz Cartesian controller on the central node (DLR LWR III, KUKA FRI)
joints:
  - name: lwr_joint_1
    stiffness_Nm_per_rad: 15000              # order reported for the big DLR LWR III joints (~15000 Nm/rad); exact value estimate
    motor_inertia_kgm2: 0.896                # estimate: rotor 3.5e-5 kgm^2 x 160^2 = 0.896
    damping_Nms_per_rad: 11.6                # estimate: 2 x 0.05 x sqrt(15000 x 0.896) = 11.6
    desired_motor_inertia_kgm2: 0.448        # B / 2 = 0.896 / 2 (see the header)
    torque_derivative_gain_Nms_per_rad: 11.6 # K_s = D, controller (13) of the paper
    tau_dot_cutoff_hz: 300                   # paper, section V
    viscous_friction_Nms_per_rad: 2.0        # estimate: order of Harmonic Drive viscous friction at the link side for this size
    coulomb_friction_Nm: 1.0                 # estimate, see the header: ~0.6 % of the 176 Nm rating
    motor_torque_limit_Nm: 264               # 1.5 x 176 Nm rated (estimate, see header)
    joint_torque_limit_Nm: 176               # KUKA LWR 4 rated torque, joint 1 (URDF effort)
    speed_limit_rad_per_s: 1.92              # KUKA LWR 4+ 110 deg/s (URDF velocity)
    gear_ratio: 160                          # Harmonic Drive 1:160, the ratio commonly cited for the LWR big joints (not verified per joint)
    encoder_counts_per_rev: 4096             # estimate, see header
    torque_sensor_noise_Nm: 0.15             # estimate: ~16 LSB rms of a strain-gauge bridge over +-300 Nm
    torque_sensor_resolution_Nm: 0.0091553   # 600 Nm / 65536 (16-bit ADC over +-300 Nm, range assumed)
    torque_sensor_offset_Nm: 0               # default robot: no offset
  - name: lwr_joint_2
    stiffness_Nm_per_rad: 15000              # as joint 1 (same drive size; order reported for the DLR LWR III), estimate
    motor_inertia_kgm2: 0.896                # estimate: rotor 3.5e-5 kgm^2 x 160^2 = 0.896 (same drive as joint 1)
    damping_Nms_per_rad: 11.6                # estimate: 2 x 0.05 x sqrt(15000 x 0.896) = 11.6
    desired_motor_inertia_kgm2: 0.448        # B / 2 = 0.896 / 2 (see the header)
    torque_derivative_gain_Nms_per_rad: 11.6 # K_s = D, controller (13) of the paper
    tau_dot_cutoff_hz: 300                   # paper, section V
    viscous_friction_Nms_per_rad: 2.0        # estimate, as joint 1
    coulomb_friction_Nm: 1.0                 # estimate, as joint 1
    motor_torque_limit_Nm: 264               # 1.5 x 176 Nm rated (estimate, see header)
    joint_torque_limit_Nm: 176               # KUKA LWR 4 rated torque, joint 2 (URDF effort)
    speed_limit_rad_per_s: 1.92              # KUKA LWR 4+ 110 deg/s (URDF velocity)
    gear_ratio: 160                          # Harmonic Drive 1:160, as joint 1
    encoder_counts_per_rev: 4096             # estimate, see header
    torque_sensor_noise_Nm: 0.15             # estimate, as joint 1
    torque_sensor_resolution_Nm: 0.0091553   # 600 Nm / 65536 (16-bit ADC over +-300 Nm, range assumed)
    torque_sensor_offset_Nm: 0               # default robot: no offset
  - name: lwr_joint_3
    stiffness_Nm_per_rad: 10000              # estimate: between the big joints (~15000) and the wrist; 100 Nm drive size
    motor_inertia_kgm2: 0.64                 # estimate: rotor 2.5e-5 kgm^2 x 160^2 = 0.64
    damping_Nms_per_rad: 8.0                 # estimate: 2 x 0.05 x sqrt(10000 x 0.64) = 8.0
    desired_motor_inertia_kgm2: 0.32         # B / 2 = 0.64 / 2 (see the header)
    torque_derivative_gain_Nms_per_rad: 8.0  # K_s = D, controller (13) of the paper
    tau_dot_cutoff_hz: 300                   # paper, section V
    viscous_friction_Nms_per_rad: 1.5        # estimate: smaller drive than joints 1-2
    coulomb_friction_Nm: 0.7                 # estimate, see the header: 0.7 % of the 100 Nm rating
    motor_torque_limit_Nm: 150               # 1.5 x 100 Nm rated (estimate, see header)
    joint_torque_limit_Nm: 100               # KUKA LWR 4 rated torque, joint 3 (URDF effort)
    speed_limit_rad_per_s: 2.23              # KUKA LWR 4+ 128 deg/s (URDF velocity)
    gear_ratio: 160                          # Harmonic Drive 1:160 (estimate: same ratio as joints 1-2, smaller size)
    encoder_counts_per_rev: 4096             # estimate, see header
    torque_sensor_noise_Nm: 0.1              # estimate: ~16 LSB rms over +-200 Nm
    torque_sensor_resolution_Nm: 0.0061035   # 400 Nm / 65536 (16-bit ADC over +-200 Nm, range assumed)
    torque_sensor_offset_Nm: 0               # default robot: no offset
  - name: lwr_joint_4
    stiffness_Nm_per_rad: 10000              # estimate, as joint 3 (same drive size)
    motor_inertia_kgm2: 0.64                 # estimate: rotor 2.5e-5 kgm^2 x 160^2 = 0.64
    damping_Nms_per_rad: 8.0                 # estimate: 2 x 0.05 x sqrt(10000 x 0.64) = 8.0
    desired_motor_inertia_kgm2: 0.32         # B / 2 = 0.64 / 2 (see the header)
    torque_derivative_gain_Nms_per_rad: 8.0  # K_s = D, controller (13) of the paper
    tau_dot_cutoff_hz: 300                   # paper, section V
    viscous_friction_Nms_per_rad: 1.5        # estimate, as joint 3
    coulomb_friction_Nm: 0.7                 # estimate, as joint 3
    motor_torque_limit_Nm: 150               # 1.5 x 100 Nm rated (estimate, see header)
    joint_torque_limit_Nm: 100               # KUKA LWR 4 rated torque, joint 4 (URDF effort)
    speed_limit_rad_per_s: 2.23              # KUKA LWR 4+ 128 deg/s (URDF velocity)
    gear_ratio: 160                          # Harmonic Drive 1:160, as joint 3 (estimate)
    encoder_counts_per_rev: 4096             # estimate, see header
    torque_sensor_noise_Nm: 0.1              # estimate, as joint 3
    torque_sensor_resolution_Nm: 0.0061035   # 400 Nm / 65536 (16-bit ADC over +-200 Nm, range assumed)
    torque_sensor_offset_Nm: 0               # default robot: no offset
  - name: lwr_joint_5
    stiffness_Nm_per_rad: 5000               # upper end of the ~2000-5000 Nm/rad quoted for LWR wrist joints (estimate; 100 Nm rating, largest wrist joint)
    motor_inertia_kgm2: 0.25                 # estimate: rotor 2.5e-5 kgm^2 (motor as joints 3-4) x 100^2 = 0.25
    damping_Nms_per_rad: 3.5                 # estimate: 2 x 0.05 x sqrt(5000 x 0.25) = 3.54
    desired_motor_inertia_kgm2: 0.125        # B / 2 = 0.25 / 2 (see the header)
    torque_derivative_gain_Nms_per_rad: 3.5  # K_s = D, controller (13) of the paper
    tau_dot_cutoff_hz: 300                   # paper, section V
    viscous_friction_Nms_per_rad: 1.0        # estimate: lower ratio and smaller gear than joints 3-4
    coulomb_friction_Nm: 0.5                 # estimate, see the header: 0.5 % of the 100 Nm rating
    motor_torque_limit_Nm: 150               # 1.5 x 100 Nm rated (estimate, see header)
    joint_torque_limit_Nm: 100               # KUKA LWR 4 rated torque, joint 5 (URDF effort)
    speed_limit_rad_per_s: 3.1               # estimate: conservative cap, LWR 4+ wrist quoted at ~180-204 deg/s (not verified offline)
    gear_ratio: 100                          # Harmonic Drive 1:100 (estimate: wrist ratio; gives the higher wrist speed)
    encoder_counts_per_rev: 4096             # estimate, see header
    torque_sensor_noise_Nm: 0.1              # estimate: ~16 LSB rms over +-200 Nm
    torque_sensor_resolution_Nm: 0.0061035   # 400 Nm / 65536 (16-bit ADC over +-200 Nm, range assumed)
    torque_sensor_offset_Nm: 0               # default robot: no offset
  - name: lwr_joint_6
    stiffness_Nm_per_rad: 3000               # within the ~2000-5000 Nm/rad quoted for LWR wrist joints (estimate)
    motor_inertia_kgm2: 0.12                 # estimate: rotor 1.2e-5 kgm^2 x 100^2 = 0.12
    damping_Nms_per_rad: 1.9                 # estimate: 2 x 0.05 x sqrt(3000 x 0.12) = 1.90
    desired_motor_inertia_kgm2: 0.06         # B / 2 = 0.12 / 2 (see the header)
    torque_derivative_gain_Nms_per_rad: 1.9  # K_s = D, controller (13) of the paper
    tau_dot_cutoff_hz: 300                   # paper, section V
    viscous_friction_Nms_per_rad: 0.5        # estimate: small wrist drive
    coulomb_friction_Nm: 0.3                 # estimate, see the header: 0.8 % of the 38 Nm rating
    motor_torque_limit_Nm: 57                # 1.5 x 38 Nm rated (estimate, see header)
    joint_torque_limit_Nm: 38                # KUKA LWR 4 rated torque, joint 6 (URDF effort)
    speed_limit_rad_per_s: 3.1               # estimate: conservative cap, as joint 5
    gear_ratio: 100                          # Harmonic Drive 1:100 (estimate: wrist ratio)
    encoder_counts_per_rev: 4096             # estimate, see header
    torque_sensor_noise_Nm: 0.05             # estimate: ~20 LSB rms over +-80 Nm
    torque_sensor_resolution_Nm: 0.0024414   # 160 Nm / 65536 (16-bit ADC over +-80 Nm, range assumed)
    torque_sensor_offset_Nm: 0               # default robot: no offset
  - name: lwr_joint_7
    stiffness_Nm_per_rad: 3000               # estimate, as joint 6 (same drive size)
    motor_inertia_kgm2: 0.12                 # estimate: rotor 1.2e-5 kgm^2 x 100^2 = 0.12
    damping_Nms_per_rad: 1.9                 # estimate: 2 x 0.05 x sqrt(3000 x 0.12) = 1.90
    desired_motor_inertia_kgm2: 0.06         # B / 2 = 0.12 / 2 (see the header)
    torque_derivative_gain_Nms_per_rad: 1.9  # K_s = D, controller (13) of the paper
    tau_dot_cutoff_hz: 300                   # paper, section V
    viscous_friction_Nms_per_rad: 0.5        # estimate, as joint 6
    coulomb_friction_Nm: 0.3                 # estimate, as joint 6
    motor_torque_limit_Nm: 57                # 1.5 x 38 Nm rated (estimate, see header)
    joint_torque_limit_Nm: 38                # KUKA LWR 4 rated torque, joint 7 (URDF effort)
    speed_limit_rad_per_s: 3.1               # estimate: conservative cap, as joint 5
    gear_ratio: 100                          # Harmonic Drive 1:100 (estimate: wrist ratio)
    encoder_counts_per_rev: 4096             # estimate, see header
    torque_sensor_noise_Nm: 0.05             # estimate, as joint 6
    torque_sensor_resolution_Nm: 0.0024414   # 160 Nm / 65536 (16-bit ADC over +-80 Nm, range assumed)
    torque_sensor_offset_Nm: 0               # default robot: no offset
controller:
  # theta_0: the set point is x_s = f(theta_0) (tool pointing down, elbow bent, in front of the
  # base), also the null-space reference. Chosen away from singularities and joint limits.
  equilibrium_rad: [0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0]
  link_stiffness_N_per_m: [800, 5000, 5000]      # paper Table I (human interaction), x y z
  link_stiffness_Nm_per_rad: [300, 300, 300]     # paper Table I, roll pitch yaw
  damping_ratio: [1, 1, 1, 1, 1, 1]              # paper V-A: critically damped
  damping_design: double_diagonalization         # paper V-A: section IV-B
  damping_loop_correction: none                  # (35) as is; "delay": corrected for the loop's first-order delays (README "Damping on the real loop")
  nullspace_stiffness_Nm_per_rad: 5              # estimate: soft, keeps the elbow near theta_0
  nullspace_damping_Nms_per_rad: 2               # estimate: makes J^T D_x J + D_n invertible, condition (18)
  torque_rate_limit_Nm_per_s: 100000             # estimate: 100 Nm per 1 ms cycle; a release 3 deg off on three joints (free-motion) needs up to ~40000 Nm/s; a set-point jump is spread over cycles
  gravity_tolerance_rad: 1.0e-12                 # near machine precision; 2-4 warm-started iterations
  gravity_max_iterations: 20                     # a contraction factor of ~0.05 reaches 1e-12 in < 10
