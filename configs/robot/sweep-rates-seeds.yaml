# Which controller survives sampled-data control on a real robot?  Both real presets,
# the three controllers, controller rates from 50 Hz to 1 kHz, five noise seeds, with
# the presets' voltage limits and encoders and Gaussian noise on every measurement
# (as in the compare files of this folder).  2 x 3 x 5 x 5 = 150 jobs of 20 s at dt = 0.5 ms.
name: robot-rates-seeds
description: real presets x controllers x rates 50 Hz - 1 kHz x 5 noise seeds, saturation, encoders, noise
base:
  name: robot-rates-seeds
  plant: {preset: pioneer-3dx}
  references:
    v: {type: constant, value: 0.5}
    phi: {type: sine, amplitude: 1.0, omega: 1.0}
  actuator: {u_max: preset}
  sensors:
    encoders: {ticks_per_rev: preset}
    noise: {v: 0.005, phi: 0.002, omega: 0.01, seed: 1}
  controller: {type: nndsc-obs, rate_hz: 100}
  simulation: {dt: 0.0005, duration: 20}   # the Burger's |a2 c| = 852 1/s needs dt < 0.59 ms
axes:
  grid:
    controller.type: [dsc, nndsc, nndsc-obs]
    controller.rate_hz: [50, 100, 200, 500, 1000]
    sensors.noise.seed: [1, 2, 3, 4, 5]
  zip:
    plant.preset: [pioneer-3dx, turtlebot3-burger]
    references.v.value: [0.5, 0.15]
plot_metrics: [ss_max_abs_error_v, ss_max_abs_error_phi]
