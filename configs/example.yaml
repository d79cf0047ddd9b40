# A first scenario: the paper's NNDSC with disturbance observer under the friction (51).
# Run it with:  wmrctl simulate configs/example.yaml
name: example-nndsc-obs-friction
description: NNDSC with observer, friction on the heading rate, paper gains (49), c1 = c2 = 20
plant:
  preset: lab-10kg        # M, r, Iw, Iv, L, k, c (the paper gives none; see docs/robots.md)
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
  k_projection: {enabled: false}   # the printed k_hat law (26); drop this line for the safeguard
simulation: {dt: 0.001, duration: 20}
output: {sample_interval: 0.01}
metrics: {settling_band_v: 0.02, steady_state_start: 5.0}
# Expected metrics for `wmrctl check`; regenerate with `wmrctl check --update`.
expect:
  rtol: 1.0e-06
  atol: 1.0e-09
  values:
    example-nndsc-obs-friction:
      settling_time_v: 0.31
      ss_max_abs_error_v: 0.007958086463831449
      ss_mean_abs_error_v: 0.0037375795402145692
      ss_max_abs_error_phi: 0.001190996125649324
      ss_mean_abs_error_phi: 0.0005158697907720759
      rms_error_v: 0.03198032549387008
      rms_error_phi: 0.010295823903993525
      iae_phi: 0.02496817077237947
      max_abs_u_r: 5.978072275669929
      max_abs_u_l: 11.564107188388133
      control_energy: 6.753787535591944
      rms_error_d: 0.24637597413281814
