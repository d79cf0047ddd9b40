# The paper's nominal case (Luo et al. 2014, Section 5): v_d = 1 m/s, phi_d = sin t,
# x1 = x2 = x3 = 0.2 at t = 0, gains (49)/(50), no external disturbance.
# Physical values: preset lab-10kg (the paper gives none; see README).
name: nominal-dsc
description: Paper 5.1 nominal tracking case, controller dsc
plant:
  preset: lab-10kg
controller:
  type: dsc
simulation:
  dt: 0.001
  duration: 20
# Expected metrics for `wmrctl check`; regenerate with `wmrctl check --update`.
expect:
  rtol: 1.0e-06
  atol: 1.0e-09
  values:
    nominal-dsc:
      settling_time_v: 0.93
      ss_max_abs_error_v: 1.6489229981431208e-09
      ss_mean_abs_error_v: 2.80276662046404e-11
      ss_max_abs_error_phi: 0.002431075765384816
      ss_mean_abs_error_phi: 0.001514217571614687
      rms_error_v: 0.06449847346473685
      rms_error_phi: 0.01595493611925037
      iae_phi: 0.07817764255456311
      max_abs_u_r: 0.9259134759013667
      max_abs_u_l: 0.5750000000000003
      control_energy: 0.9260583178322028
      rms_error_d: null
