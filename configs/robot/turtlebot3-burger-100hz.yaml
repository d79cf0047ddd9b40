# The three controllers on a real robot (docs/robots.md): controller at the preset's
# typical rate (100 Hz, zero-order hold), motor voltage limited to the preset's supply,
# v and omega from the preset's wheel encoders, Gaussian noise on every measurement.
# The paper's heading reference phi_d = sin t; v_d = 0.15 m/s (within the robot's top speed).
# Noise levels are the project's assumptions (an encoder-based odometry, a gyro-grade
# heading), not datasheet values.
name: robot-turtlebot3-burger-100hz
description: DSC, NNDSC, NNDSC + observer on turtlebot3-burger at 100 Hz with saturation, encoders and noise
controllers: [dsc, nndsc, nndsc-obs]
gains:
  dsc: {rate_hz: preset}
  nndsc: {rate_hz: preset}
  nndsc-obs: {rate_hz: preset}
scenario:
  plant: {preset: turtlebot3-burger}
  references:
    v: {type: constant, value: 0.15}
    phi: {type: sine, amplitude: 1.0, omega: 1.0}
  actuator: {u_max: preset}
  sensors:
    encoders: {ticks_per_rev: preset}
    noise: {v: 0.005, phi: 0.002, omega: 0.01, seed: 1}
  simulation: {dt: 0.0005, duration: 20}   # the Burger's |a2 c| = 852 1/s needs dt < 0.59 ms
variants:
  - label: nominal
    set: {}
  - label: friction
    set:
      disturbances: [{type: friction, Fc: 1.5, B: 0.8}]
