"""Parameter sweeps and Monte Carlo on Dask.

* ``design``: sweep files, grid/LHS/random designs, fingerprints; ``tasks``: one sample
  on a worker (a table from run kind to sample function); ``engine``: the Dask engine and
  its journal; ``gust_study``: the Monte Carlo over turbulence seeds on the engine.
"""
