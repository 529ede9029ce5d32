"""``trajscale robots``: the robots shipped with trajscale, with their joints, tool and limits; or
what was read from a URDF file (``trajscale robots FILE.urdf``)."""

from __future__ import annotations

import argparse

from trajscale import _core


def robots() -> list[dict]:
    """Each shipped robot: ``name``, ``dof``, ``tool_frame``, nominal torque ``limits`` [N·m or N]
    and which joints are ``revolute``."""
    return _core.robots()


def format_table(rows: list[dict]) -> str:
    """The robots as an aligned text table."""
    lines = [f"{'robot':18} {'dof':>3}  {'tool frame':16} {'joints':10} torque limits [N·m or N]"]
    for r in rows:
        joints = "".join("R" if revolute else "P" for revolute in r["revolute"])
        limits = ", ".join(f"{v:g}" for v in r["limits"])
        lines.append(f"{r['name']:18} {r['dof']:>3}  {r['tool_frame']:16} {joints:10} {limits}")
    return "\n".join(lines)


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers ``trajscale robots``."""
    parser = sub.add_parser("robots", help="list the shipped robots, or show what is read from a URDF file")
    parser.add_argument("urdf", nargs="?", help="a URDF file: print its joints, limits, tool frame and warnings")
    parser.set_defaults(func=_command)


def _command(args: argparse.Namespace) -> int:
    if args.urdf is not None:
        from trajscale import robots as robot_models

        print(robot_models.describe_file(args.urdf))
        return 0
    print(format_table(robots()))
    print("\nR: revolute, P: prismatic. Use one in a scenario as [robot] name = \"...\".")
    return 0
