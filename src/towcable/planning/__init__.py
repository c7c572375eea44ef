"""Motion planning on the simple models (CasADi, IPOPT), flown on the multi-link cable.

* :mod:`~towcable.planning.settings` — the ``[plan]`` section (plain validated data);
* :mod:`~towcable.planning.dynamics` — the simple model's equations as CasADi functions
  (eq. 4 is the same function the compiled kernel runs);
* :mod:`~towcable.planning.ocp` — direct collocation, minimum time or minimum effort;
* :mod:`~towcable.planning.fly` — the plan replayed on the truth, open loop and with a
  time-varying LQR along it.

CasADi is imported only by the planning modules.
"""
