"""Index layout of the closed-loop state, the parameter vector and the sampled output.

Every compiled kernel reads scenarios as flat float64 arrays; this module is the one
place that says which slot holds what.  The constants are plain module-level ints, so
numba folds them into the compiled code.

State of one scenario: the plant and the observer, then the controller's own states
(``X_S`` on, in the order the controller declares them; :mod:`wmrctl.scenario.controllers`)::

    v, phi, omega, x, y, Z, s[0:n_s]

The parameter vector holds the engine's slots (``P_*`` below, ``N_PARAMS`` of them) and
then the controller's own parameters (``P_S`` on, in the order of its parameter model).
"""

# --- closed-loop state -------------------------------------------------------------
X_V = 0          # x1 = v, linear velocity (m/s)
X_PHI = 1        # x2 = phi, heading (rad)
X_OMEGA = 2      # x3 = phi', heading rate (rad/s)
X_POSX = 3       # path x, integrated from x' = v cos(phi) (m)
X_POSY = 4       # path y, integrated from y' = v sin(phi) (m)
X_Z = 5          # observer auxiliary variable Z, (13)/(19)
X_S = 6          # the controller's own states start here

# the plant signals: no controller state may take one of these names
PLANT_SIGNALS = ("t", "v", "phi", "omega", "x", "y", "Z", "u1", "u2", "u_r", "u_l", "d", "d_hat",
                 "v_ref", "phi_ref", "u_r_cmd", "u_l_cmd")


# --- reference codes (v_d and phi_d) -------------------------------------------------
REF_CONSTANT = 0
REF_STEP = 1
REF_RAMP = 2
REF_SINE = 3
REF_WIDTH = 6    # [type, offset, amplitude, omega, phase, t0]

# --- disturbance codes ---------------------------------------------------------------
DIST_NONE = 0
DIST_FRICTION = 1
DIST_STEP = 2
DIST_SINE = 3
DIST_WIDTH = 6   # [type, start, p1, p2, p3, p4]
FRICTION_ON_HEADING_RATE = 0.0
FRICTION_ON_LINEAR_VELOCITY = 1.0

# --- parameter vector ----------------------------------------------------------------
# true plant (k * k_scale, c * c_scale), used only by the plant
P_A1C_TRUE = 0
P_B1K_TRUE = 1
P_A2C_TRUE = 2
P_B2K_TRUE = 3
# nominal model, the only values controllers and observer know: the law's m is
# p[P_M:P_M + M_WIDTH] = [a1c, b1k, a2c, b2k, a1, b1, a2, b2, k, c]
P_M = 4
M_WIDTH = 10
P_A1 = 8
P_B1 = 9
P_A2 = 10
P_B2 = 11
P_K = 12
P_C = 13
# controller: its code (wmrctl.scenario.controllers), where its recorded states are
P_CTRL = 14
P_S_ALPHA_F = 15  # index in x of the state named alpha_f, -1.0: none (same below)
P_S_KHAT = 16     # ... k_hat
P_S_TH1 = 17      # ... theta1_hat[0]
P_S_TH2 = 18      # ... theta2_hat[0]
P_S_NTH = 19      # entries of theta1_hat (and of theta2_hat)
P_FILT = 20       # index in x of the controller's filter state, stepped exactly in sampled-data control; -1.0: none
P_FILT_TAU = 21   # its time constant (s)
P_FREEZE_LO = 22  # x[P_FREEZE_LO:P_FREEZE_HI]: the adaptive states held by the actuator's freeze_adaptation (A2)
P_FREEZE_HI = 23
P_N_S = 24        # number of controller states
# observer and compensation
P_OBS = 25       # 1.0: observer (19) and compensation (20)-(22) on
P_C1 = 26
P_C2 = 27
P_UD_KHAT = 28   # 1.0: u_D uses k_hat instead of the nominal k
# integration
P_DIV_LIMIT = 29
# references
P_VREF = 30                      # REF_WIDTH slots
P_PHIREF = P_VREF + REF_WIDTH    # REF_WIDTH slots
_B = P_PHIREF + REF_WIDTH
P_PATH = _B            # 1.0: integrate the path x, y (0.0 when nothing will show it)
# actuator (project's addition): saturation of the wheel voltages at the plant input
P_SAT = _B + 1             # 1.0: clip u_r to [P_UR_MIN, P_UR_MAX] and u_l to [P_UL_MIN, P_UL_MAX]
P_UR_MIN = _B + 2
P_UR_MAX = _B + 3
P_UL_MIN = _B + 4
P_UL_MAX = _B + 5
P_SAT_FREEZE = _B + 6     # 1.0: theta_hat and k_hat stop adapting while a wheel saturates
# sampled-data control (project's addition)
P_CTRL_EVERY = _B + 7     # RK4 steps per controller period; 0.0: continuous control
P_DELAY = _B + 8          # input delay in controller samples
# sensors (project's addition), drawn at the controller rate
P_NOISE_V = _B + 9        # sigma of the noise on the measured v (m/s)
P_NOISE_PHI = _B + 10      # sigma on phi (rad)
P_NOISE_OMEGA = _B + 11    # sigma on omega (rad/s)
P_SEED = _B + 12           # noise seed, an integer below 2^53
P_ENC_TICKS = _B + 13      # encoder ticks per wheel revolution; 0.0: v, omega measured directly
P_WHEEL_R = _B + 14        # wheel radius r (m), for the encoders
P_HALF_AXLE = _B + 15      # half axle L (m), for the encoders
P_STEP_RATE = _B + 16      # steps per second N when dt is the double nearest 1/N; 0.0: times are i * dt
# the controller's scalar states recorded as time-series columns of their own, after the
# fixed OUT_COLUMNS: x[P_EXTRA0:P_EXTRA0 + P_N_EXTRA] (names: wmrctl.engine.pack.extra_columns)
P_EXTRA0 = _B + 17
P_N_EXTRA = _B + 18
N_PARAMS = _B + 19
P_S = N_PARAMS   # the controller's own parameters start here
P_K1 = P_S       # the first of them: k1 of DSC and NNDSC
# NNDSC's k_hat bounds in its p (wmrctl.physics.controllers.nndsc: P_K_MIN, P_K_MAX)
P_K_MIN = P_S + 16
P_K_MAX = P_S + 17

# --- sampled output columns ----------------------------------------------------------
OUT_COLUMNS = (
    "t", "v", "v_ref", "phi", "phi_ref", "omega", "u1", "u2", "u_r", "u_l",
    "d", "d_hat", "k_hat", "x", "y", "alpha_f",
    # project's addition: the controller's commanded wheel voltages (u_r, u_l above are
    # the applied ones, after saturation and delay; equal when neither is on)
    "u_r_cmd", "u_l_cmd",
    "theta1_norm", "theta2_norm",   # ||theta1_hat||, ||theta2_hat|| of (25)/(32), for the k_hat figure
)
O_T = 0
O_V = 1
O_VREF = 2
O_PHI = 3
O_PHIREF = 4
O_OMEGA = 5
O_U1 = 6
O_U2 = 7
O_UR = 8
O_UL = 9
O_D = 10
O_DHAT = 11
O_KHAT = 12
O_X = 13
O_Y = 14
O_ALPHA_F = 15
O_UR_CMD = 16
O_UL_CMD = 17
O_TH1N = 18
O_TH2N = 19
N_OUT = len(OUT_COLUMNS)

# --- run status ----------------------------------------------------------------------
STATUS_OK = 0
STATUS_DIVERGED = 1
