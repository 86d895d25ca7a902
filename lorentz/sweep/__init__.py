"""Sweeps: any grid of configuration keys × seeds, for any regime, on local workers or on Ray.

  grid.py         the grid and its tasks, checked before anything starts (``build_sweep``)
  task.py         one task: train or resume, evaluate through the regime's plug-in, write its result
  backends.py     where tasks run: local worker processes (``ray_backend.py``: Ray remote calls)
  engine.py       the driver: skip what is done, schedule the rest, rebuild results.jsonl
  report.py       DIR/report.html: per-cell means with bootstrap intervals, verdict counts, plots
  command.py      ``python -m lorentz sweep`` (its arguments import nothing heavy)
"""
