"""Matching the simple model to the cable: the paper's eqs. 11-21, schedules, calibrations.

* plane: ``plane`` (eqs. 11-21, eq. 21's predictor), ``schedule`` (the speed and length
  schedule), ``calibration`` (K1, K2 and the schedule fitted to multi-link runs),
  ``gain_fit`` (the least-squares fit of the gains, with their confidence intervals),
  ``pull`` (the matched pull: the cable's pull on the tow aircraft that a link does not
  carry);
* turning: ``orbit`` (the match carried to the steady orbit), ``turn_calibration`` (the
  pendulum scheduled over speed, length and turn radius), ``turn_study`` (into and out of
  a turn, the calibration's training and held-out runs).
"""
