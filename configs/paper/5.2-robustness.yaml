# Paper 5.2: k and c of the true plant scaled together to 200 %, 300 % and 50 %;
# the controller knows only the nominal values.  Figure 8 (velocity error).
name: paper-5.2-robustness
description: NNDSC under plant scalings of k and c
controllers: [nndsc]
scenario:
  plant:
    preset: lab-10kg
  simulation:
    dt: 0.001
    duration: 20
variants:
  - label: "k,c x2"
    set: {plant.k_scale: 2.0, plant.c_scale: 2.0}
  - label: "k,c x3"
    set: {plant.k_scale: 3.0, plant.c_scale: 3.0}
  - label: "k,c x0.5"
    set: {plant.k_scale: 0.5, plant.c_scale: 0.5}
figures: [standard, velocity_error_variants]
