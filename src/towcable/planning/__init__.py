"""Motion planning on the simple models (CasADi, IPOPT), flown on the multi-link cable.

* :mod:`~towcable.sections` — the ``[plan]`` section (plain validated data, beside the
  other case sections);
* :mod:`~towcable.planning.dynamics` — the simple model's equations as CasADi functions
  (eq. 4 is the same function the compiled kernel runs);
* :mod:`~towcable.planning.ocp` — direct collocation, minimum time or minimum effort;
* :mod:`~towcable.planning.fly` — the plan replayed on the truth, open loop and with a
  time-varying LQR along it.

CasADi is imported only by the planning modules.
"""
