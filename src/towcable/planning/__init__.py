"""Optimal maneuvers planned on the simple model by collocation, flown on the cable.

* ``collocation``: the Radau transcription both plans use;
* ``ocp``: the plane plan (speed and tip targets) by Radau collocation;
* ``turn_plan``: turn entries on the turn-matched pendulum on the same transcription;
* ``fly``: a plan replayed open loop and with a time-varying LQR along it.
"""
