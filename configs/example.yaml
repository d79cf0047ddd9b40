# A first scenario: the paper's NNDSC with disturbance observer under the friction (51).
# Run it with:  wmrctl simulate configs/example.yaml
name: example-nndsc-obs-friction
description: NNDSC with observer, friction on the heading rate, paper gains (49), c1 = c2 = 20
plant:
  preset: lab-10kg        # M, r, Iw, Iv, L, k, c (the paper gives none; see README)
  k_scale: 1.0            # true k = k_scale * nominal k
  c_scale: 1.0            # true c = c_scale * nominal c
initial_state: {v: 0.2, phi: 0.2, omega: 0.2}
references:
  v: {type: constant, value: 1.0}
  phi: {type: sine, amplitude: 1.0, omega: 1.0}
disturbances:
  - {type: friction, Fc: 1.5, B: 0.8, velocity: heading_rate}
controller:
  type: nndsc-obs
  k1: 20
  k2: 20
  k3: 20
  tau: 0.01
  rbf: {nodes: 11, centre_min: -5, centre_max: 5, sigma: 1.5}
  observer: {c1: 20, c2: 20}
simulation: {dt: 0.001, duration: 20}
output: {sample_interval: 0.01}
metrics: {settling_band_v: 0.02, steady_state_start: 5.0}
