"""Controller laws: the paper's DSC (34), (35) and NNDSC (25)-(33), and the baselines
PID, SMC and integrator backstepping, all of one signature
``law(t, x, r, m, s, p, ds) -> (u1, u2)`` (docs/controllers.md).  The observer and the
compensation (20)-(22) are added by the engine for the ``*-obs`` types.
"""
