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
