joint:
  rate_hz: 3000
  motor_inertia_kgm2: 0.5
  desired_motor_inertia_kgm2: 0.1
  stiffness_Nm_per_rad: 10000
  damping_Nms_per_rad: 20
  torque_derivative_gain_Nms_per_rad: 10
  tau_dot_cutoff_hz: 300
  motor_torque_limit_Nm: 500
