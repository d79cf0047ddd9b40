# NNDSC and NNDSC + observer on the TurtleBot3 Burger for 600 s, with the gains found by
#   wmrctl tune configs/search/tune-nndsc-burger.yaml
# (rounded; the project's design for this robot, not the paper's gains (49), which lose
# tracking here: docs/robots.md, "A design for the Burger").  The real loop of
# configs/robot/turtlebot3-burger-100hz.yaml (100 Hz, 11.1 V, encoders, noise), with
# noise seeds the search never saw, friction, k and c doubled, and the ideal continuous loop.
#   wmrctl compare -c configs/robot/turtlebot3-burger-nndsc-designed.yaml
name: burger-nndsc-designed
description: NNDSC (designed gains) on turtlebot3-burger, 600 s, real loop and ideal loop
controllers: [nndsc, nndsc-obs]
gains:
  nndsc: &designed {rate_hz: preset, k1: 12.2, k2: 49, k3: 180, eta1: 17, m1: 0.00285, eps: 0.00017}
  nndsc-obs: *designed
scenario:
  plant: {preset: turtlebot3-burger}
  references:
    v: {type: constant, value: 0.15}
    phi: {type: sine, amplitude: 1.0, omega: 1.0}
  actuator: {u_max: preset}
  sensors:
    encoders: {ticks_per_rev: preset}
    noise: {v: 0.005, phi: 0.002, omega: 0.01, seed: 11}
  simulation: {dt: 0.00025, duration: 600}   # dt < 0.29 ms for |a2 c| = 1704 1/s of k, c x2
variants:
  - label: nominal
    set: {}
  - label: friction
    set:
      sensors.noise.seed: 12
      disturbances: [{type: friction, Fc: 0.05, B: 0.02}]
  - label: "k,c x2"
    set: {sensors.noise.seed: 13, plant.k_scale: 2.0, plant.c_scale: 2.0}
  - label: continuous, no noise
    set: {controller.rate_hz: null, sensors.noise.v: 0, sensors.noise.phi: 0, sensors.noise.omega: 0, sensors.encoders: null}
