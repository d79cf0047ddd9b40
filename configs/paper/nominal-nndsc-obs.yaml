# The paper's nominal case (Luo et al. 2014, Section 5): v_d = 1 m/s, phi_d = sin t,
# x1 = x2 = x3 = 0.2 at t = 0, gains (49)/(50), no external disturbance.
# Physical values: preset lab-10kg (the paper gives none; see README).
name: nominal-nndsc-obs
description: Paper 5.1 nominal tracking case, controller nndsc-obs
plant:
  preset: lab-10kg
controller:
  type: nndsc-obs
simulation:
  dt: 0.001
  duration: 20
