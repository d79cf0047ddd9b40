# NNDSC gains for the TurtleBot3 Burger on its real loop: controller at the preset's
# 100 Hz (zero-order hold), voltages limited to its 11.1 V, v and omega from its 12-bit
# wheel encoders, Gaussian noise on every measurement (the levels of configs/robot/).
# The paper's gains (49) lose tracking on this robot (docs/robots.md, "A design for the
# Burger", says why); this searches the gains, sigma-modification m1 and epsilon of the
# k_hat gain instead, on three noise seeds, one with a light heading-rate friction.
# k_min = 0.01 keeps the safeguard's lower bound well below the Burger's k = 0.126.
# Each metric is divided by its value under the paper's gains (normalise: true).
#   wmrctl tune configs/search/tune-nndsc-burger.yaml     (3,750 runs of 30 s, about 12 s)
kind: tune
name: tune-nndsc-burger
description: NNDSC gains for turtlebot3-burger at 100 Hz with saturation, encoders and noise (v_d = 0.15 m/s, phi_d = sin t)
base:
  name: nndsc-burger-100hz
  plant: {preset: turtlebot3-burger}
  controller: {type: nndsc, rate_hz: preset, k_projection: {enabled: true, k_min: 0.01}}
  actuator: {u_max: preset}
  sensors:
    encoders: {ticks_per_rev: preset}
    noise: {v: 0.005, phi: 0.002, omega: 0.01, seed: 1}
  references:
    v: {type: constant, value: 0.15}
    phi: {type: sine, amplitude: 1.0, omega: 1.0}
  simulation: {dt: 0.0005, duration: 30}   # the Burger's |a2 c| = 852 1/s needs dt < 0.59 ms
scenarios:
  - label: seed 1
  - label: seed 2
    set: {sensors.noise.seed: 2}
  - label: seed 3, friction
    set: {sensors.noise.seed: 3, disturbances: [{type: friction, Fc: 0.05, B: 0.02}]}
params:
  controller.k1: {low: 1, high: 200, scale: log}   # k T <= 2 at 100 Hz: the forward-Euler update
  controller.k2: {low: 1, high: 200, scale: log}   # of the sampled controller stays stable
  controller.k3: {low: 1, high: 200, scale: log}
  controller.eta1: {low: 0.2, high: 200, scale: log}
  controller.m1: {low: 0.0006, high: 0.6, scale: log}
  controller.eps: {low: 1.0e-5, high: 1.0e-2, scale: log}
objective:
  terms: {ss_max_abs_error_phi: 1.0, ss_max_abs_error_v: 1.0}
  normalise: true
  aggregate: max
constraints:
  outcome_ok: true
search: {seed: 1, generations: 25, population: 48}
