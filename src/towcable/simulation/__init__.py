"""Simulation: the one integration loop and its result.

* ``simulate``: :func:`~towcable.simulation.simulate.simulate` integrates any plane or 3-D
  system piece by piece (cut at breakpoints and re-meshes, bounded memory);
* ``result``: :class:`~towcable.simulation.result.Result` with success, status and
  message, and files written whole or not at all.
"""
