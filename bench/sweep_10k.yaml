# Benchmark sweep: 10,000 scenarios of the paper's friction case under NNDSC with
# observer (20 s, dt = 1e-3, 20,000 RK4 steps each), k and c of the true plant drawn
# uniformly from 50 % to 300 %.  Run: wmrctl sweep bench/sweep_10k.yaml --no-plots
name: bench-sweep-10k
base:
  name: bench
  plant: {preset: lab-10kg}
  disturbances: [{type: friction, Fc: 1.5, B: 0.8}]
  controller: {type: nndsc-obs}
  simulation: {dt: 0.001, duration: 20}
axes:
  random:
    n: 10000
    seed: 6
    params:
      plant.k_scale: {dist: uniform, low: 0.5, high: 3.0}
      plant.c_scale: {dist: uniform, low: 0.5, high: 3.0}
plot_metrics: [ss_max_abs_error_phi, ss_max_abs_error_v]
