"""Issue 24's table: MSEE-MI against MSEE-MI with the full (P1) continuation, and MASR-Seq.

Reads two ``bench_schemes.py --json`` outputs:

* ``RUNS``: the code to judge against a ref, with MSEE-MI and MASR-Seq
  (``bench_schemes.py --against REF --sets paper,seeds,angles,pave --json RUNS``);
* ``FULL``: MSEE-MI of the same code with ``patience=None`` in (P1)
  (``bench_schemes.py --schemes msee-mi --sets paper,angles,pave
  --options '{"p1": {"patience": null}}' --json FULL``),

and prints, per drop, MSEE-MI now, at the ref and with the full continuation,
MASR-Seq's MSEE now, and the means per drop set.

    python benchmarks/mi_choice_table.py RUNS FULL
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_schemes import drop_set  # noqa: E402


def main(runs_file: str, full_file: str) -> int:
    runs = json.loads(Path(runs_file).read_text())
    full = {str(r["drop"]): r for r in json.loads(Path(full_file).read_text())["current"]
            if r["scheme"] == "msee-mi"}
    now = {(str(r["drop"]), r["scheme"]): r for r in runs["current"]}
    ref = {(str(r["drop"]), r["scheme"]): r for r in runs["ref"] or []}
    print(f"now: {runs['info']['head'][:7]}, ref: {runs['info'].get('ref')}, full (P1): "
          f"{json.loads(Path(full_file).read_text())['info']['head'][:7]}")
    print("| drop | MSEE-MI now | at the ref | full (P1) | now / full | MASR-Seq now | "
          "MI above MASR | (P1) chosen after round 1 |")
    print("|---|---|---|---|---|---|---|---|")
    sets: dict = {}
    for d in map(str, runs["info"]["drops"]):
        mi, masr = now[(d, "msee-mi")], now.get((d, "masr-seq"))
        old = ref.get((d, "msee-mi"))
        f = full.get(d)
        chosen = "p1" in mi.get("blocks", [])[1:]
        cells = [d, f"{mi['msee']:.2f}", f"{old['msee']:.2f}" if old else "-",
                 f"{f['msee']:.2f}" if f else "-",
                 f"{100 * mi['msee'] / f['msee']:.2f} %" if f else "-",
                 f"{masr['msee']:.2f}" if masr else "-",
                 ("yes" if mi["msee"] > masr["msee"] else "**no**") if masr else "-",
                 "yes" if chosen else "no"]
        print("| " + " | ".join(cells) + " |")
        s = sets.setdefault(drop_set(d), {"now": [], "ref": [], "full": []})
        s["now"].append(mi["msee"])
        if old:
            s["ref"].append(old["msee"])
        if f:
            s["full"].append(f["msee"])
    print()
    mean = lambda xs: sum(xs) / len(xs)  # noqa: E731
    for name, s in sets.items():
        line = f"{name}: MSEE-MI mean {mean(s['now']):.3f} now"
        if s["ref"]:
            line += f", {mean(s['ref']):.3f} at the ref ({100 * mean(s['now']) / mean(s['ref']):.2f} %)"
        if len(s["full"]) == len(s["now"]):
            line += (f", {mean(s['full']):.3f} with the full (P1) "
                     f"({100 * mean(s['now']) / mean(s['full']):.2f} %)")
        print(line)
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2]))
