# Paper 5.3: friction (51) F = Fc sgn(w) + B w, Fc = 1.5, B = 0.8, acting on the
# heading rate; observer c1 = c2 = 20.  Figures 9 (d and d_hat) and 10 (heading error).
name: paper-5.3-friction
description: Heading tracking under Coulomb and viscous friction, three controllers
controllers: [dsc, nndsc, nndsc-obs]
scenario:
  plant:
    preset: lab-10kg
  disturbances:
    - type: friction
      Fc: 1.5
      B: 0.8
      velocity: heading_rate
  simulation:
    dt: 0.001
    duration: 20
