"""Names of the metrics, as they appear in files: ``metrics.csv``, ``summary.csv``, the
``expect:`` blocks and a sweep's ``plot_metrics``.  Computed in :mod:`wmrctl.outputs.analysis.metrics`;
the outcome columns in :mod:`wmrctl.outputs.analysis.outcomes`."""

OUTCOME_COLUMNS = ("outcome", "outcome_t", "reason", "t_end")
"""Columns before the metrics in ``metrics.csv`` and ``summary.csv``: the run's outcome
(ok, diverged, adaptation_collapsed, lost_tracking; failed for a sweep job whose worker
raised), the time of its event (empty when ok), why, and the time the run reached."""

METRIC_COLUMNS = (
    "settling_time_v",
    "ss_max_abs_error_v", "ss_mean_abs_error_v",
    "ss_max_abs_error_phi", "ss_mean_abs_error_phi",
    "rms_error_v", "rms_error_phi", "iae_phi",
    "max_abs_u_r", "max_abs_u_l", "control_energy",
    "rms_error_d",
)
