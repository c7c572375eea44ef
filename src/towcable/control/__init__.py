"""Control design on the towed-cable models: linearisation, cable modes, closed loop.

* :func:`~towcable.control.linearize.linearize` — exact (complex-step) state-space models
  of the single-link, improved, calibrated and multi-link models at a steady tow;
* :func:`~towcable.control.modes.cable_modes` — the multi-link cable's modes;
* :mod:`towcable.control.closed_loop` — any model flown under a sampled controller;
* :mod:`towcable.control.lqr` — the tip-height LQR designed on a simple model and flown
  on the multi-link model (``towcable control``).

python-control is imported only by the functions that return its objects.
"""
