"""Write the results table of docs/performance.md from bench/results/*.json.

    python -m bench.report [--stdout] [--quick-ok]

For each benchmark id the latest full run (``<id>.json``) is used; a quick run
(``<id>-quick.json``) only when there is no full one (marked "quick"). The table replaces
what is between the ``<!-- bench-table:start -->`` and ``<!-- bench-table:end -->`` markers
of docs/performance.md (the rest of the page — the analysis — is left alone); ``--stdout``
prints it instead.
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path
from typing import Any

from bench.common import RESULTS_DIR

__all__ = ["load_results", "render_table", "main"]

DOC = Path(__file__).resolve().parents[1] / "docs" / "performance.md"
START, END = "<!-- bench-table:start -->", "<!-- bench-table:end -->"
ORDER = ["P1", "P2", "P3a", "P3b", "P4", "P5", "P6", "P7"]


def load_results(results_dir: Path = RESULTS_DIR, quick_ok: bool = True
                 ) -> dict[str, dict[str, Any]]:
    """``{id: result dict}``: the full run of each id, else its quick run."""
    out: dict[str, dict[str, Any]] = {}
    for path in sorted(results_dir.glob("*.json")):
        try:
            data = json.loads(path.read_text())
        except (OSError, ValueError):
            continue
        rid = data.get("id")
        if not rid:
            continue
        quick = bool(data.get("quick"))
        if quick and not quick_ok:
            continue
        have = out.get(rid)
        if have is None or (have.get("quick") and not quick) or (
                bool(have.get("quick")) == quick and data.get("date", "") > have.get("date", "")):
            out[rid] = data
    return out


def _num(v: Any) -> str:
    if v is None:
        return "—"
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    return f"{f:.3g}"


def _ratio(v: Any) -> str:
    try:
        return f"{float(v):.3f}"
    except (TypeError, ValueError):
        return "—"


def _cell(text: Any) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def render_table(results: dict[str, dict[str, Any]]) -> str:
    """The markdown table, one row per benchmark id."""
    head = ("| id | what | date (UTC) | machine | command | median | p99 | baseline median "
            "| ratio | goal | met |")
    lines = [head, "|" + "---|" * 11]
    ids = [i for i in ORDER if i in results] + sorted(set(results) - set(ORDER))
    for rid in ids:
        r = results[rid]
        ours, base, unit = r.get("ours") or {}, r.get("baseline") or {}, r.get("unit", "")
        met = "yes" if r.get("met") else "**no**"
        if not r.get("correct", True):
            met += " (WRONG RESULTS)"
        cmd = r.get("command", "") + (" (quick)" if r.get("quick") and "--quick" not in
                                      r.get("command", "") else "")
        lines.append("| " + " | ".join(_cell(x) for x in (
            rid, r.get("what", ""), r.get("date", "").replace("+00:00", ""), r.get("machine", ""),
            f"`{cmd}`", f"{_num(ours.get('median'))} {unit}", f"{_num(ours.get('p99'))} {unit}",
            f"{_num(base.get('median'))} {unit}" if base else "—",
            _ratio(r.get("ratio")), r.get("goal", ""), met)) + " |")
    return "\n".join(lines) + "\n"


def write_doc(table: str, doc: Path = DOC) -> None:
    """Put ``table`` between the markers of ``doc`` (appended with markers if missing)."""
    block = f"{START}\n{table}{END}"
    text = doc.read_text() if doc.exists() else "# Performance\n\n"
    if START in text and END in text:
        text = re.sub(re.escape(START) + r".*?" + re.escape(END), lambda _m: block, text,
                      flags=re.S)
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    doc.write_text(text)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--stdout", action="store_true", help="print the table only")
    parser.add_argument("--no-quick", action="store_true", help="ignore quick runs")
    args = parser.parse_args(argv)
    results = load_results(quick_ok=not args.no_quick)
    if not results:
        print(f"no results in {RESULTS_DIR}")
        return 1
    table = render_table(results)
    if args.stdout:
        print(table, end="")
    else:
        write_doc(table)
        print(f"wrote the table of {len(results)} benchmarks to {DOC}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
