"""``python -m lorentz reproduce``: all of the paper through the sweep engine, and one page of it.

  plan.py      the parts (each regime's ``Regime.paper``), --parts and --seeds, each sweep's tasks
  run.py       run the parts' sweeps in order, resumable; DIR/reproduce.json keeps the plan and wall times
  page.py      DIR/index.html and DIR/paper.json from the task directories (means, bootstrap intervals,
               verdict counts, the paper's values, wall times, the Ray estimate); --publish copies them
  command.py   the command's arguments (light: nothing heavy is imported for ``--help``) and what it does
"""
