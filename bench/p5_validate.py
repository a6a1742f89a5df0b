"""P5: ``sugar validate`` of a generated file with 1,000 components and 3,000 events.

Baseline in the same run: loading the same file with PyYAML alone (``yaml.safe_load``).
Goal: ≤ 1 s absolute for the whole ``sugar validate`` command on this machine; the ratio
(in-process validation / PyYAML load) is reported.

    python -m bench.p5_validate [--quick]
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

from bench.common import BenchResult, as_dict, emit, parse_args, stats

__all__ = ["generate_system", "main"]


def generate_system(n_components: int = 1000, n_events: int = 3000) -> str:
    """A valid system file (YAML text) on the demo components."""
    lines = ["version: 1", "name: generated", "topics:"]
    n_groups = n_components // 2
    for g in range(n_groups):
        lines.append(f"  bat{g}: {{name: /g{g}/battery, type: Float32}}")
        lines.append(f"  cmd{g}: {{name: /g{g}/cmd_vel, type: Twist}}")
    lines.append("components:")
    for g in range(n_groups):
        lines += [
            f"  battery{g}:",
            "    type: demo.battery",
            f"    outputs: [bat{g}]",
            f"    config: {{loop_rate: 5.0, drain_per_second: {1 + g % 5}.0}}",
            f"  driver{g}:",
            "    type: demo.driver",
            f"    inputs: [bat{g}]",
            f"    outputs: [cmd{g}]",
            f"    depends_on: [battery{g}]",
            "    config: {speed: 0.5}",
        ]
    lines.append("events:")
    for e in range(n_events):
        g = e % n_groups
        kind = e % 3
        if kind == 0:
            lines += [f"  low{e}:", f"    when: bat{g}.data < {10 + e % 50}.0",
                      "    on_change: true", f"    do: [driver{g}.halt]"]
        elif kind == 1:
            lines += [f"  fast{e}:", f"    when: cmd{g}.linear.x > 0.4 and bat{g}.data < 90",
                      "    do:", "      - action: log",
                      f"        msg: \"fast ${{cmd{g}.linear.x}}\""]
        else:
            lines += [f"  ok{e}:", f"    when: bat{g}.data >= 80.0",
                      "    keep_event_delay: 1.0", f"    do: [driver{g}.resume]"]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    args = parse_args(__doc__ or "", argv)
    n_comp, n_ev, repeats = (1000, 3000, 3) if not args.quick else (1000, 3000, 2)
    text = generate_system(n_comp, n_ev)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "generated.yaml"
        path.write_text(text)

        from sugarcoat.system.validate import validate_file

        base, ours = [], []
        for _ in range(repeats):
            t0 = time.perf_counter()
            yaml.safe_load(path.read_text())
            base.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            result = validate_file(path)
            ours.append(time.perf_counter() - t0)
        errors = [d for d in result.diagnostics if d.severity == "error"]

        sugar = str(Path(sys.executable).with_name("sugar"))
        cli = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            proc = subprocess.run([sugar, "validate", str(path)], capture_output=True, text=True)
            cli.append(time.perf_counter() - t0)
        ok = proc.returncode == 0 and not errors

    s_ours, s_base, s_cli = stats(ours), stats(base), stats(cli)
    ratio = s_ours.median / s_base.median
    notes = [f"file: {n_comp} components, {n_ev} events, {len(text) / 1e6:.2f} MB",
             f"in-process validate_file median {s_ours.median:.3f} s; "
             f"PyYAML safe_load median {s_base.median:.3f} s",
             f"`sugar validate` command wall time median {s_cli.median:.3f} s "
             f"(interpreter start and imports included)"]
    if not ok:
        notes.append(f"validation FAILED: exit {proc.returncode}; {proc.stdout[:500]}")
    res = BenchResult(
        id="P5", what="sugar validate, 1,000 components / 3,000 events",
        command="python -m bench.p5_validate" + (" --quick" if args.quick else ""),
        unit="s", ours=as_dict(s_cli), baseline=as_dict(s_base), ratio=ratio,
        goal="≤ 1 s absolute (sugar validate command); ratio vs PyYAML reported",
        met=s_cli.median <= 1.0, correct=ok, notes=notes, quick=args.quick,
        extra={"in_process": as_dict(s_ours)},
    )
    return emit(res, save=not args.no_save)


if __name__ == "__main__":
    raise SystemExit(main())
