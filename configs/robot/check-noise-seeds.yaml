# A small robot sweep for the reproducibility checks: the three controllers on the
# Pioneer 3-DX at 100 Hz with its voltage limit, encoders and measurement noise, two
# noise seeds; 6 jobs of 5 s.  `wmrctl check` runs it with 1 and 2 workers and compares
# the summaries byte for byte (the noise is keyed by seed, sample and channel).
name: check-noise-seeds
description: pioneer-3dx at 100 Hz, saturation, encoders, noise, two seeds, three controllers
base:
  name: check-noise-seeds
  plant: {preset: pioneer-3dx}
  references:
    v: {type: constant, value: 0.5}
    phi: {type: sine, amplitude: 1.0, omega: 1.0}
  actuator: {u_max: preset}
  sensors:
    encoders: {ticks_per_rev: preset}
    noise: {v: 0.005, phi: 0.002, omega: 0.01, seed: 1}
  controller: {type: nndsc-obs, rate_hz: 100}
  simulation: {dt: 0.0005, duration: 5}
  metrics: {steady_state_start: 2.5}
axes:
  grid:
    controller.type: [dsc, nndsc, nndsc-obs]
    controller.rate_hz: [100]
    sensors.noise.seed: [1, 2]
# Expected metrics for `wmrctl check`; regenerate with `wmrctl check --update`.
expect:
  rtol: 1.0e-06
  atol: 1.0e-09
  values:
    job-00000:
      settling_time_v: 0.93
      ss_max_abs_error_v: 0.007984121971524927
      ss_mean_abs_error_v: 0.0020827241745618595
      ss_max_abs_error_phi: 0.004056418903049419
      ss_mean_abs_error_phi: 0.0022005987742267172
      rms_error_v: 0.054769406463258244
      rms_error_phi: 0.03261395532032671
      iae_phi: 0.059787538839860224
      max_abs_u_r: 5.456892924414808
      max_abs_u_l: 6.278121685719307
      control_energy: 207.25915742348974
      rms_error_d: null
    job-00001:
      settling_time_v: 0.9400000000000001
      ss_max_abs_error_v: 0.011449382885039494
      ss_mean_abs_error_v: 0.0028255314261266913
      ss_max_abs_error_phi: 0.0035106410014608125
      ss_mean_abs_error_phi: 0.0016144389011224735
      rms_error_v: 0.054293349791282634
      rms_error_phi: 0.032663289456086486
      iae_phi: 0.05916107518905288
      max_abs_u_r: 5.500119746264094
      max_abs_u_l: 6.264852482773925
      control_energy: 209.85670827618623
      rms_error_d: null
    job-00002:
      settling_time_v: null
      ss_max_abs_error_v: 0.22788733391562704
      ss_mean_abs_error_v: 0.09174547121201672
      ss_max_abs_error_phi: 0.04500037286427973
      ss_mean_abs_error_phi: 0.02901899008421176
      rms_error_v: 0.1370672597247398
      rms_error_phi: 0.034335195152277814
      iae_phi: 0.1395784933979365
      max_abs_u_r: 12.0
      max_abs_u_l: 12.0
      control_energy: 723.3389055360528
      rms_error_d: null
    job-00003:
      settling_time_v: null
      ss_max_abs_error_v: 0.23532254924734958
      ss_mean_abs_error_v: 0.0959519358821644
      ss_max_abs_error_phi: 0.045184896511701586
      ss_mean_abs_error_phi: 0.02993041455446499
      rms_error_v: 0.13598100201884805
      rms_error_phi: 0.03427609176067756
      iae_phi: 0.1395527151051495
      max_abs_u_r: 12.0
      max_abs_u_l: 12.0
      control_energy: 716.3846078864409
      rms_error_d: null
    job-00004:
      settling_time_v: null
      ss_max_abs_error_v: 0.21846212109666419
      ss_mean_abs_error_v: 0.09394976463775756
      ss_max_abs_error_phi: 0.04543379146310979
      ss_mean_abs_error_phi: 0.029948316921622465
      rms_error_v: 0.14250854724601072
      rms_error_phi: 0.03542963704371496
      iae_phi: 0.1470394436061221
      max_abs_u_r: 12.0
      max_abs_u_l: 12.0
      control_energy: 770.9423668288734
      rms_error_d: 16.560356532997055
    job-00005:
      settling_time_v: 5.0
      ss_max_abs_error_v: 0.2732435512141432
      ss_mean_abs_error_v: 0.09957088996057507
      ss_max_abs_error_phi: 0.048169949580808016
      ss_mean_abs_error_phi: 0.03073347590891786
      rms_error_v: 0.1438287593742581
      rms_error_phi: 0.03523836682010512
      iae_phi: 0.14595962581369717
      max_abs_u_r: 12.0
      max_abs_u_l: 12.0
      control_energy: 770.4762465764189
      rms_error_d: 16.82492821628839
