# HRPCable (LIRMM): 6 DOF, 8 cables, fully constrained.
# Geometry, mass, drums and limits as published; the inertia is an estimate
# (none is published). MPC weights of Santos et al., ICRA 2020 but K_U and
# the velocity weights (tuned in simulation, see below); no sampling time: 10 ms is ours.
name: hrpcable
motion: spatial
gravity: [0, 0, -9.81]
platform:
  mass: 23.0305
  center_of_mass: [0, 0, 0]
  inertia: [2.2, 2.2, 2.2]
cables:
  - { frame: [-4.1948, -1.7756, 3.0136], platform: [-0.2492, 0.2021, 0.1291] }
  - { frame: [-3.8532, -1.3288, 0.2429], platform: [-0.2483, 0.2021, -0.2112] }
  - { frame: [-3.7834, 1.3632, 0.2441], platform: [-0.2488, -0.2021, -0.2876] }
  - { frame: [-4.0968, 1.8087, 3.0151], platform: [-0.1909, -0.2743, 0.2230] }
  - { frame: [4.1016, 1.7823, 3.0206], platform: [0.2483, -0.2021, 0.2112] }
  - { frame: [3.7872, 1.3318, 0.2484], platform: [0.1887, -0.2749, -0.2987] }
  - { frame: [3.7722, -1.3400, 0.2488], platform: [0.2503, 0.2019, -0.2090] }
  - { frame: [4.0825, -1.7894, 3.0190], platform: [0.2482, 0.2021, 0.1291] }
tension: { min: 100.0, max: 400.0 }
home: [0, 0, 1.2, 0, 0, 0]
mpc:
  dt: 0.01
  prediction_horizon: 6
  control_horizon: 3
  weights:
    state: [2e7, 2e7, 3.3e7, 2e7, 2e7, 2e7, 1.0583e3, 4.6687e3, 1.0229e4, 3.6973e3, 3.6973e3, 3.6973e3]   # velocity: see the end
    tension: 1.0e-4           # the paper's 3.3e-3 biases the pose in steady state once stretch is modelled
    tension_rate: 0.3
drives:
  drum_radius: 0.075
  gear_ratio: 25
  max_motor_velocity: 600
  cable_stiffness: 1e5        # EA of the 4 mm synthetic cables, N: lengths account for stretch
  cable_damping: 200          # N s/m: the twist accounts for the cables' stretch rate
  relaxation_fraction: 0.25   # synthetic cables are 1.25 EA stiff against changes faster than
  relaxation_time: 1.6        # s: their creep's fast branch (FIDELITY.md); the stretch in the pose follows it
  actuation_delay: 0.012      # s: EtherCAT drives act a 10 ms period + 2 ms after the sensors are read (FIDELITY.md)
  velocity_time_constant: 0.01  # s: the drives' velocity loop as a first-order lag
  load_pin_filter: 0.0106     # s: the load-pin amplifiers' 15 Hz first-order filter
tension_loop:
  kp: 2.4e-3                  # (m/s)/N: 0.77 of a deadbeat step against the cables' fast stiffness 1.25 EA (the default is 1/8), to track τ_d while cables stretch
  ki: 1.5e-2                  # (m/s)/(N s): 3e-2 loses cables 50 % stiffer than described (ROBUSTNESS.md)

# Velocity weights: the paper's (~1e-3) are zero in effect against 2e7, and
# the loop without bounds is then unstable (ρ 1.0016 at 6.4 Hz, held in
# practice by the cables at τ_min); 0.9 % of the derived ones (`cdpr check`'s
# first suggested fix; the 0.6 % before were chosen before the delay and the
# relaxation were declared) damp the 4.5 Hz mode and let the offset-free
# disturbance estimate take its derived gain, 1 - exp(-dt/0.1 s) = 0.095,
# instead of 0.05: payload 6.37 -> 5.86 mm on the exact plant, and no worse
# with cables 25-50 % stiffer or 25 % softer than described (FIDELITY.md).
# `cdpr check` still warns: ζ 0.047 at 4.5 Hz at home (0.032 before), 0.027
# at 22 Hz at 0.38 rad of yaw (the least before: 0.029 at 4.5 Hz).
