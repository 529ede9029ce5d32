"""One scaler configuration, written once: the scenario's ``[scaler]`` keys, defaults and ranges and
the Python constructors' keywords and defaults are derived here from the core's ``ScalerConfig``
(exported by Rust) and compared; any difference fails. (The C struct's defaults are compared with
the same Rust type in ``crates/trajscale-c/src/config.rs``.) ``Progress`` and ``StopReport``: the
Python classes, their stubs and reprs have the C header's fields, which are the core's."""

import ast
import json
import math
import re
from pathlib import Path

import pytest

import trajscale as ts
from trajscale import _core

STUB = Path(ts.__file__).with_name("_core.pyi")
REQUIRED = object()
SCENARIO = """
name = "mirror"
[robot]
name = "positioning_tool"
[path.paper_circle]
duration = 2.0
[[runs]]
name = "a"
timing = "error"
"""


def flat(table: dict, prefix: str = "") -> dict:
    """``{"policy": {"e1": 1}}`` as ``{"policy.e1": 1}``."""
    out = {}
    for key, value in table.items():
        if isinstance(value, dict):
            out.update(flat(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def stub_parameters(cls: str) -> dict:
    """The stub's ``cls.__new__`` parameters after ``cls`` with their defaults (``REQUIRED``: none)."""
    tree = ast.parse(STUB.read_text())
    node = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == cls)
    new = next(n for n in node.body if isinstance(n, ast.FunctionDef) and n.name == "__new__")
    args = new.args
    positional = args.args[1:]
    defaults = [REQUIRED] * (len(positional) - len(args.defaults)) + [ast.literal_eval(d) for d in args.defaults]
    out = {a.arg: d for a, d in zip(positional, defaults)}
    out.update({a.arg: REQUIRED if d is None else ast.literal_eval(d) for a, d in zip(args.kwonlyargs, args.kw_defaults)})
    return out


def test_the_scenarios_scaler_table_is_the_cores_default():
    loaded = _core.Scenario.parse(SCENARIO, "mirror.toml", ".")
    assert json.loads(loaded.settings_json("a"))["scaler"] == _core.scaler_defaults()


def test_scaler_keys_are_every_key_of_the_core_by_its_short_name():
    defaults = _core.scaler_defaults()
    paths = {f"scaler.{k}" for k in flat(defaults)}
    paths |= {f"scaler.policy.{k}" for params in _core.policy_defaults().values() for k in params}
    assert set(_core.SCALER_KEYS.values()) == paths
    for short, path in _core.SCALER_KEYS.items():
        assert short == ("policy" if path == "scaler.policy.kind" else path.rsplit(".", 1)[1])


def test_time_scaler_keywords_and_defaults_are_the_cores():
    defaults = _core.scaler_defaults()
    stub = stub_parameters("TimeScaler")
    assert list(stub)[:3] == ["duration", "t_check", "policy"]
    keywords = {k: v for k, v in stub.items() if k not in ("duration", "t_check", "policy")}
    assert keywords == {k: v for k, v in defaults.items() if k not in ("t_check", "policy")}
    # The runtime reads exactly these keywords, with these defaults.
    params = {k: v for k, v in defaults["policy"].items() if k != "kind"}
    scaler = ts.TimeScaler(2.0, defaults["t_check"], ts.SemiConstant(**params))
    assert scaler.config == defaults
    with pytest.raises(ts.ConfigError) as info:
        ts.TimeScaler(2.0, 0.1, ts.SemiConstant(**params), colour=3)
    assert info.value.field == "colour"


CLASSES = {"semi_constant": "SemiConstant", "hyperbolic": "Hyperbolic", "speed_aware": "SpeedAware"}


def test_policy_and_nearest_constructors_take_the_cores_parameters():
    policies = _core.policy_defaults()
    assert set(policies) == set(CLASSES)
    for kind, cls in CLASSES.items():
        assert list(stub_parameters(cls)) == list(policies[kind])
        scaler = ts.TimeScaler(2.0, 0.1, getattr(ts, cls)(**policies[kind]))
        assert scaler.config["policy"] == {"kind": kind, **policies[kind]}
    nearest = _core.scaler_defaults()["nearest"]
    stub = stub_parameters("Nearest")
    assert (stub["back"], stub["samples"]) == (nearest["back"], None)  # None: the core's count
    assert nearest["ahead"] is None  # infinite: the rest of the path


PROBES = [-1.0, 0.0, 0.3, 0.5, 1.0, 2.0, 20.0, math.inf, math.nan]


def scenario_accepts(loaded, key: str, value) -> bool:
    try:
        loaded.check("a", [{key: value}])
        return True
    except _core.ScenarioError as err:
        assert "scaler" in str(err)
        return False


def python_accepts(path: str, value) -> bool:
    defaults = _core.scaler_defaults()
    policies = _core.policy_defaults()
    try:
        if path.startswith("policy."):
            kind = next(k for k in CLASSES if path[7:] in policies[k])
            getattr(ts, CLASSES[kind])(**{**policies[kind], path[7:]: value})
        elif path.startswith("nearest."):
            ts.TimeScaler(2.0, defaults["t_check"], ts.SemiConstant(**policies["semi_constant"]), nearest={path[8:]: value})
        else:
            t_check = value if path == "t_check" else defaults["t_check"]
            keywords = {} if path == "t_check" else {path: value}
            ts.TimeScaler(2.0, t_check, ts.SemiConstant(**policies["semi_constant"]), **keywords)
        return True
    except (ts.TrajscaleError, TypeError, OverflowError):
        return False


@pytest.mark.parametrize("path", sorted(k[7:] for k in _core.SCALER_KEYS.values() if k != "scaler.policy.kind" and k != "scaler.mode" and k != "scaler.initial_check"))
def test_the_scenario_and_python_accept_the_same_values_of_each_key(path):
    kind = next((k for k, params in _core.policy_defaults().items() if path[7:] in params), "semi_constant")
    loaded = _core.Scenario.parse(SCENARIO + f'scaler.policy.kind = "{kind}"\n', "mirror.toml", ".")
    probes = [int(p) for p in PROBES if math.isfinite(p) and p == int(p)] if path.endswith("samples") else PROBES
    for value in probes:
        assert scenario_accepts(loaded, f"scaler.{path}", value) == python_accepts(path, value), (path, value)


HEADER = Path(__file__).resolve().parents[2] / "crates" / "trajscale-c" / "include" / "trajscale.h"


def header_fields(struct: str) -> list[str]:
    """The field names of ``typedef struct struct { ... } struct;`` in the C header, in order."""
    text = HEADER.read_text()
    body = text[text.index(f"typedef struct {struct} {{") : text.index(f"}} {struct};")]
    lines = (line.strip() for line in body.splitlines())
    return [line.rstrip(";").split()[-1] for line in lines if line.endswith(";")]


def stub_properties(cls: str) -> list[str]:
    """The stub's properties of ``cls``, in order."""
    tree = ast.parse(STUB.read_text())
    node = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == cls)
    methods = (n for n in node.body if isinstance(n, ast.FunctionDef))
    return [m.name for m in methods if any(isinstance(d, ast.Name) and d.id == "property" for d in m.decorator_list)]


@pytest.mark.parametrize(("cls", "struct"), [("Progress", "TsProgress"), ("StopReport", "TsStopReport")])
def test_progress_and_stop_report_have_the_c_structs_fields(cls, struct):
    # The C struct has the core's fields in the core's order (checked in crates/trajscale-c), and
    # the Python class converts from the core exhaustively: here its attributes, its stub and its
    # repr must have the same fields.
    defaults = _core.policy_defaults()
    scaler = ts.TimeScaler(2.0, 0.1, ts.SemiConstant(**defaults["semi_constant"]), rate_accel=2.0, rate_jerk=20.0)
    scaler.update(0.0, 0.0)
    value = scaler.progress() if cls == "Progress" else scaler.stop()
    fields = header_fields(struct)
    assert fields, struct
    assert stub_properties(cls) == fields
    assert sorted(n for n in dir(value) if not n.startswith("_")) == sorted(fields)
    assert repr(value).startswith(f"{cls}(")
    assert re.findall(r"(\w+)=", repr(value)) == fields

