"""The commands as installed: console scripts that name real entry functions, and --version."""

from __future__ import annotations

from importlib.metadata import entry_points

import pytest

from lorentz import __version__

SCRIPTS = {"lorentz": "lorentz.__main__:main", "lorentz-robotics": "robotics.__main__:run",
           "lorentz-horizon": "analysis.horizon:main", "lorentz-report": "analysis.report:main"}


def test_every_command_is_a_console_script():
    found = {ep.name: ep.value for ep in entry_points(group="console_scripts") if ep.name in SCRIPTS}
    assert found == SCRIPTS


@pytest.mark.parametrize("name", sorted(SCRIPTS))
def test_version_everywhere(capsys, name):
    main = next(ep for ep in entry_points(group="console_scripts") if ep.name == name).load()
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0
    assert capsys.readouterr().out.strip().endswith(__version__)


# ---------------------------------------------------------------- --help loads no heavy library (issue 14)

HEAVY = ("torch", "scipy", "sympy", "matplotlib", "rerun", "ompl", "ray")
PROBE = """import runpy, sys
sys.argv = [sys.argv[1]] + sys.argv[2:]
try:
    runpy.run_module(sys.argv[0], run_name="__main__", alter_sys=True)
except SystemExit as e:
    assert e.code in (0, None), e.code
print(" ".join(sorted(m for m in sys.modules if m.split(".")[0] in {heavy!r} or m.startswith("robotics."))))
"""


def _imported_by(*argv: str) -> set[str]:
    """The heavy libraries and robotics modules a fresh interpreter has imported after ``python -m ARGV``."""
    import subprocess
    import sys

    res = subprocess.run([sys.executable, "-c", PROBE.format(heavy=set(HEAVY)), *argv], capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    return set(res.stdout.strip().splitlines()[-1].split())


@pytest.mark.parametrize("argv", [("robotics", "--help"), ("robotics", "suite", "--help"),
                                  ("robotics", "plan6d", "--help"), ("lorentz", "--help"),
                                  ("lorentz", "train", "--help"), ("lorentz", "sweep", "--help"),
                                  ("lorentz", "reproduce", "--help"),
                                  ("analysis.horizon", "--help"),
                                  ("analysis.report", "--help")], ids=" ".join)
def test_help_imports_no_heavy_library(argv):
    assert {m.split(".")[0] for m in _imported_by(*argv)} & set(HEAVY) == set()


def test_robotics_help_imports_only_the_chosen_commands_module():
    # every regime command is listed with its help, but the module that fills one is imported
    # only when that command is the one chosen
    assert {m for m in _imported_by("robotics", "--help") if m.endswith((".plan", ".plan_command", ".reproduce",
                                                                           ".suite", ".regime"))} == set()
    chosen = _imported_by("robotics", "suite", "--help")
    assert "robotics.planar2d.reproduce" in chosen
    assert not chosen & {"robotics.planar2d.suite", "robotics.planar2d.regime", "robotics.manipulator6d.reproduce",
                         "robotics.manipulator6d.plan_command", "robotics.planar2d.plan"}


def test_a_regime_names_its_parts_and_imports_them_on_first_access():
    import fractions

    from lorentz.train.regime import Command, Regime

    r = Regime("lazy", "fractions:Fraction", "fractions:Fraction", "fractions:Fraction", "math:sqrt",
               commands=(Command("go", "do it", "json:dumps"),))
    assert object.__getattribute__(r, "config_cls") == "fractions:Fraction"  # stored as the name
    assert r.config_cls is fractions.Fraction and r.default() == 0 and r.make_field(4.0) == 2.0
    assert r.config_cls is r.config_cls  # resolved once, then kept
    for bad in ({"make_task": "no_colon"}, {"default": ":attr"}, {"make_field": 3}):
        with pytest.raises(ValueError, match="lazy"):
            Regime(**{"name": "lazy", "config_cls": "a:b", "default": "a:b", "make_task": "a:b", "make_field": "a:b",
                      **bad})
    with pytest.raises(ValueError, match="twice"):
        Regime("lazy", "a:b", "a:b", "a:b", "a:b", commands=(Command("go", "x", "a:b"), Command("go", "y", "a:c")))
    with pytest.raises(ValueError, match="module:attribute"):
        Command("go", "do it", "nocolon")
