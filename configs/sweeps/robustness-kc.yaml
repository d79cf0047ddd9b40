# The paper's robustness study (5.2) as a fine sweep: k and c of the true plant scaled
# independently from 50 % to 300 %, all three controllers, which know only the nominal
# values.  26 x 26 x 3 = 2,028 jobs.
name: robustness-kc
description: k_scale x c_scale from 0.5 to 3, DSC, NNDSC and NNDSC with observer, paper's 5.2 widened
base: ../paper/nominal-nndsc.yaml
axes:
  grid:
    controller.type: [dsc, nndsc, nndsc-obs]
    plant.k_scale: linspace(0.5, 3.0, 26)
    plant.c_scale: linspace(0.5, 3.0, 26)
plot_metrics: [ss_max_abs_error_v, ss_max_abs_error_phi, settling_time_v]
