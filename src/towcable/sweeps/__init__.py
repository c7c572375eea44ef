"""Parameter sweeps and Monte Carlo on Dask (design, tasks, engine)."""
