"""A command whose optional package is missing ends with one line naming the extra that installs it.

The packages are hidden from a subprocess (``sys.modules[name] = None`` makes ``import name`` fail as
if it were not installed); the wheel test (tests/wheel/check_wheel.py) does the same on a real lean
install."""

import subprocess
import sys
import textwrap
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

import pytest

from trajscale.extras import MissingExtra, require

ROOT = Path(__file__).resolve().parents[2]


def cli_without(hidden, *args):
    code = f"import sys\nfor m in {hidden!r}: sys.modules[m] = None\nfrom trajscale.cli import main\nsys.exit(main(sys.argv[1:]))"
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize(
    "hidden, args, extra",
    [
        (["optuna"], ["tune", "paper_sim2", "--space", "t_check=0.02:0.1", "--trials", "1"], "tune"),
        (["pyarrow"], ["tune", "paper_sim2", "--space", "t_check=0.02:0.1", "--trials", "1"], "tune"),
        (["pyarrow"], ["sweep", "paper_sim2", "--grid", "t_check=0.05"], "sweep"),
        (["ray"], ["sweep", "paper_sim2", "--grid", "t_check=0.05", "--ray"], "ray"),
        (["toppra"], ["run", "ur5_pick_place"], "toppra"),
    ],
)
def test_a_missing_extra_is_one_line_naming_it(tmp_path, hidden, args, extra):
    done = cli_without(hidden, *args, "--out", str(tmp_path / "out"))
    lines = done.stderr.strip().splitlines()
    if args[0] == "run":  # runs fail alone: the failed run's line, then the count of failures
        assert done.returncode == 1 and len(lines) == 2 and "1 of" in lines[1], done.stderr
    else:
        assert done.returncode == 2 and len(lines) == 1, done.stderr
    assert f"needs the `{hidden[0]}` package: pip install 'trajscale[{extra}]'" in lines[0]


def test_every_named_extra_exists_and_installs_the_package():
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    for extra, module in [("tune", "optuna"), ("tune", "pyarrow"), ("sweep", "pyarrow"), ("ray", "ray"), ("toppra", "toppra")]:
        assert any(d.split(">")[0].split("[")[0].lower() == module for d in extras[extra]), (extra, module)


def test_require_imports_what_is_there_and_names_what_is_not():
    assert require("json", "x", "f").dumps([1]) == "[1]"
    with pytest.raises(MissingExtra, match=r"^the thing needs the `no_such_package_x` package: pip install 'trajscale\[things\]'$"):
        require("no_such_package_x.sub", "things", "the thing")
    assert issubclass(MissingExtra, ValueError) and issubclass(MissingExtra, ImportError)


def test_a_package_whose_own_import_fails_is_not_reported_as_missing(tmp_path, monkeypatch):
    (tmp_path / "broken_pkg_x").mkdir()
    (tmp_path / "broken_pkg_x" / "__init__.py").write_text(textwrap.dedent("import no_such_dependency_x\n"))
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(ModuleNotFoundError) as err:
        require("broken_pkg_x", "x", "f")
    assert err.type is ModuleNotFoundError and err.value.name == "no_such_dependency_x"
