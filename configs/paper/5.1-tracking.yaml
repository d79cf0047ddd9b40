# Paper 5.1: trajectory tracking, DSC (50) against NNDSC (49).  Figures 4-7.
name: paper-5.1-tracking
description: Velocity and heading tracking of DSC and NNDSC, nominal plant, no disturbance
controllers: [dsc, nndsc]
scenario:
  plant:
    preset: lab-10kg
  simulation:
    dt: 0.001
    duration: 20
