"""The wheel as a user installs it, checked from a fresh venv outside the repository (`make test-wheel`).

Usage: ``VENV/bin/python tests/wheel/check_wheel.py WHEEL``, with the wheel (and nothing else) installed
in VENV. The reference for what the wheel must hold is the repository itself (``git ls-files``): every
file of ``python/trajscale`` (modules, URDFs, scenarios, licences, the stub, ``py.typed``) and the
project's LICENSE. Then every module imports from the venv, the lean install has none of the extras,
the CLI's main commands run, and the commands that need an extra name it in one line.
"""

from __future__ import annotations

import importlib
import importlib.util
import subprocess
import sys
import sysconfig
import tempfile
import zipfile
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[2]
CLI = Path(sys.executable).parent / "trajscale"
SITE = Path(sysconfig.get_paths()["purelib"]).resolve()
failures: list[str] = []
passed = 0


def check(what: str, ok: bool, detail: str = "") -> None:
    global passed
    print(f"{'ok  ' if ok else 'FAIL'} {what}" + (f": {detail}" if detail and not ok else ""))
    if ok:
        passed += 1
    else:
        failures.append(what)


def source_files() -> list[str]:
    out = subprocess.run(["git", "ls-files", "python/trajscale"], cwd=ROOT, capture_output=True, text=True, check=True)
    return [f.removeprefix("python/") for f in out.stdout.split()]


def check_contents(wheel: Path) -> None:
    names = set(zipfile.ZipFile(wheel).namelist())
    missing = [f for f in source_files() if f not in names]
    check(f"the wheel holds every file of python/trajscale ({len(source_files())})", not missing, f"missing {missing}")
    check("the wheel holds the native module", any(n.startswith("trajscale/_core") and n.endswith(".so") for n in names))
    check("the wheel holds the project's LICENSE", any(n.endswith(".dist-info/licenses/LICENSE") or n.endswith(".dist-info/LICENSE") for n in names), sorted(n for n in names if "dist-info" in n))
    check("the wheel is abi3 (one wheel for every CPython >= 3.10)", "-abi3-" in wheel.name, wheel.name)


def check_imports() -> None:
    modules = sorted(f.removesuffix(".py").replace("/", ".").removesuffix(".__init__") for f in source_files() if f.endswith(".py"))
    for name in modules:
        try:
            module = importlib.import_module(name)
            where = Path(module.__file__ or "").resolve()
            check(f"import {name}", SITE in where.parents, f"not imported from the venv's site-packages: {where}")
        except Exception as err:  # noqa: BLE001 - any failure is the finding
            check(f"import {name}", False, f"{type(err).__name__}: {err}")
    extras = [m for m in ("optuna", "pyarrow", "toppra", "scipy", "ray", "pinocchio", "mujoco", "pytest") if importlib.util.find_spec(m)]
    check("the lean install pulls none of the extras", not extras, f"installed: {extras}")


def cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(CLI), *args], capture_output=True, text=True, timeout=600)


def check_commands(tmp: Path) -> None:
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    done = cli("--version")
    check("trajscale --version", done.returncode == 0 and done.stdout.strip() == version, done.stdout + done.stderr)
    shipped = tomllib.loads((ROOT / "python/trajscale/data/robots/robots.toml").read_text())
    done = cli("robots")
    check("trajscale robots lists every shipped robot", done.returncode == 0 and all(r in done.stdout for r in shipped), done.stdout + done.stderr)
    done = cli("reproduce", "--out", str(tmp / "paper"))
    wanted = ["summary.json", "sim1/scaled.csv", "sim2/nearest.csv", *(f"fig{k}.png" for k in range(5, 9))]
    absent = [w for w in wanted if not (tmp / "paper" / w).is_file()]
    check("trajscale reproduce writes the CSVs, figures 5-8 and summary.json", done.returncode == 0 and not absent, f"{done.stderr} missing {absent}")
    done = cli("run", "panda_circle", "--out", str(tmp / "panda"))
    check("trajscale run panda_circle (a shipped URDF robot)", done.returncode == 0 and (tmp / "panda" / "summary.json").is_file(), done.stderr)
    needs = {
        "tune": ["tune", "paper_sim2", "--space", "t_check=0.02:0.1", "--trials", "1", "--out", str(tmp / "tune")],
        "sweep": ["sweep", "paper_sim2", "--grid", "t_check=0.05", "--out", str(tmp / "sweep")],
        "toppra": ["run", "ur5_pick_place", "--out", str(tmp / "ur5")],
    }
    for extra, args in needs.items():
        done = cli(*args)
        lines = done.stderr.strip().splitlines()
        if args[0] == "run":  # runs fail alone: the failed run's line, then the count of failures
            ok = done.returncode == 1 and len(lines) == 2 and "1 of" in lines[1]
        else:
            ok = done.returncode == 2 and len(lines) == 1
        ok = ok and f"pip install 'trajscale[{extra}]'" in lines[0]
        check(f"trajscale {' '.join(args[:2])} without its extra names `trajscale[{extra}]` in one line", ok, done.stderr)


def main() -> int:
    wheel = Path(sys.argv[1])
    check_contents(wheel)
    check_imports()
    with tempfile.TemporaryDirectory() as tmp:
        check_commands(Path(tmp))
    print(f"wheel {wheel.name} ({wheel.stat().st_size / 1e6:.1f} MB): {passed} passed, {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
