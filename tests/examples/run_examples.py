"""Runs every example in examples/ (`make test-examples`) and checks that the mirrored ones agree.

Python examples run with this interpreter, Rust ones through `cargo run --example` (the core crate's
`[[example]]` entries), C and C++ ones from the binaries `make test-c` builds. Each must exit 0; the
examples of one number that mirror each other across languages (the same motion, the same numbers)
must print the same output.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
BUILD = ROOT / "crates/trajscale-c/build"
#: Examples that print the same line in every language listed (02_governed_rate.cpp puts the same
#: calls in a ros2_control-shaped controller, so it is not a mirror).
MIRRORED = {"01_control_loop": (".py", ".rs", ".c", ".cpp"), "02_governed_rate": (".py", ".rs", ".c")}


def command(example: Path) -> list[str]:
    if example.suffix == ".py":
        return [sys.executable, str(example)]
    if example.suffix == ".rs":
        return [os.environ.get("CARGO", "cargo"), "run", "-q", "--release", "-p", "trajscale", "--example", example.stem]
    return [str(BUILD / example.suffix.lstrip(".") / example.stem)]


def main() -> int:
    examples = sorted(p for p in EXAMPLES.iterdir() if p.name[:2].isdigit() and p.suffix in (".py", ".rs", ".c", ".cpp"))
    outputs: dict[str, str] = {}
    failed = []
    for example in examples:
        done = subprocess.run(command(example), cwd=ROOT, capture_output=True, text=True, timeout=600)
        outputs[example.name] = done.stdout
        ok = done.returncode == 0
        print(f"{'ok  ' if ok else 'FAIL'} examples/{example.name}: {done.stdout.strip().splitlines()[-1] if done.stdout.strip() else ''}")
        if not ok:
            print(done.stderr, file=sys.stderr)
            failed.append(example.name)
    for stem, suffixes in MIRRORED.items():
        seen = {s: outputs.get(stem + s) for s in suffixes}
        ok = None not in seen.values() and len(set(seen.values())) == 1
        print(f"{'ok  ' if ok else 'FAIL'} {stem}.{{{','.join(s[1:] for s in suffixes)}}} print the same output")
        if not ok:
            print("\n".join(f"  {stem}{s}: {out!r}" for s, out in seen.items()), file=sys.stderr)
            failed.append(stem)
    print(f"examples: {len(examples) + len(MIRRORED) - len(failed)} passed, {len(failed)} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
