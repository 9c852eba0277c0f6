"""The command line of the experiments: ``reproduce`` (Figs. 2 to 10) and ``stress``."""
from __future__ import annotations

import os

from ..reproduce import stress as _stress
from ..reproduce.cache import default_cache_dir, jsonable
from ..reproduce.experiments import C3_READINGS, MODES
from ..reproduce.pipeline import check_figures, reproduce
from ..reproduce.runner import BACKENDS
from . import check_jobs, check_output_dir, check_output_file, write_result

__all__ = ["add_reproduce_parser", "cmd_reproduce", "add_stress_parser", "cmd_stress"]


def add_reproduce_parser(subparsers):
    """Add ``reproduce`` to the command line's subparsers; returns the parser."""
    pr = subparsers.add_parser(
        "reproduce", help="run every scheme Section IV needs and write Figs. 2-10, CSVs, "
                          "montecarlo.csv and summary.json")
    pr.add_argument("--out", required=True, metavar="DIR", help="output directory")
    pr.add_argument("--jobs", type=int, default=1, metavar="J",
                    help="parallel runs (-1 = all cores; default 1)")
    pr.add_argument("--mode", default=None, choices=list(MODES),
                    help="sweep size (default $THZUUR_BOOK_MODE or 'full')")
    pr.add_argument("--backend", default="loky", choices=list(BACKENDS),
                    help="joblib backend (default loky)")
    pr.add_argument("--scheduler", default=None, metavar="ADDR",
                    help="dask scheduler address, e.g. tcp://127.0.0.1:8786 (with --backend dask)")
    pr.add_argument("--cache", default=None, metavar="DIR",
                    help="cache directory (default $THZUUR_CACHE or .cache/thzuur)")
    pr.add_argument("--figures", default=None, metavar="LIST",
                    help="comma-separated subset, e.g. fig2,fig7,montecarlo (default all)")
    pr.add_argument("--no-progress", action="store_true", help="no progress bar")
    pr.set_defaults(func=cmd_reproduce)
    return pr


def cmd_reproduce(args) -> int:
    """Run :func:`reproduce` from parsed arguments; print the headline numbers."""
    if args.scheduler is not None and args.backend != "dask":
        raise ValueError("--scheduler is only used with --backend dask")
    check_jobs(args.jobs, "--jobs")
    figures = None
    if getattr(args, "figures", None) is not None:
        figures = check_figures(f.strip() for f in args.figures.split(",") if f.strip())
        if not figures:
            raise ValueError(f"--figures {args.figures!r} names no figure; give a comma-separated "
                             "list such as fig2,fig7,montecarlo, or leave it out for all")
    check_output_dir(args.out, "--out")  # output folders first, before any run
    cache = getattr(args, "cache", None)
    if cache:
        check_output_dir(cache, "--cache")
    else:                                 # $THZUUR_CACHE or the default folder
        env = os.environ.get("THZUUR_CACHE", "").strip()
        check_output_dir(default_cache_dir(), "THZUUR_CACHE" if env else "the run cache")
    try:
        s = reproduce(args.out, mode=args.mode, n_jobs=args.jobs, backend=args.backend,
                      scheduler=args.scheduler, progress=not args.no_progress,
                      cache_dir=cache, figures=figures)
    except OSError as exc:   # a full disk while writing: the runs are in the cache already
        name = exc.filename or "a file"
        raise ValueError(f"cannot write {name} ({exc.strerror or exc}); every finished run is "
                         f"kept in the run cache ({cache or default_cache_dir()}): free some "
                         "space and run the same command again") from None
    print(f"mode {s['mode']}: {s['runs']['distinct']} runs "
          f"({s['runs']['cache_hits']} from the cache), {s['wall_s']:.1f} s")
    for sch, v in s["default_setup"].items():
        g = v["gain_pct_over_initial"]
        print(f"  {sch:>10}: MSEE {v['msee_mbit_per_joule']:.3f} Mbit/J"
              + ("" if sch == "initial" or g is None else f" ({g:+.1f} % over initial)")
              + f", {v['iterations']} iteration(s)" + ("" if v["feasible"] else ", INFEASIBLE"))
    for c3 in C3_READINGS:
        mine = [c["verdict"] for c in s.get("claims", []) if c["c3_mode"] == c3]
        if mine:
            print(f"  claims, C3 {c3}: {mine.count('holds')} hold, {mine.count('partly')} partly, "
                  f"{mine.count('does not hold')} do not (of {len(mine)})")
    print(f"wrote {len(s['files'])} files to {args.out}")
    return 0


def add_stress_parser(subparsers):
    """Add ``stress`` to the command line's subparsers; returns the parser."""
    ps = subparsers.add_parser(
        "stress", help="run schemes on many random settings; count infeasible designs, "
                       "crashes and objective falls")
    ps.add_argument("--draws", type=int, required=True, metavar="N", help="number of settings")
    ps.add_argument("--seed", type=int, default=0, metavar="S", help="stream of settings (default 0)")
    ps.add_argument("--schemes", default=",".join(_stress.DEFAULT_SCHEMES), metavar="LIST",
                    help="comma-separated schemes (default: the five optimisers)")
    ps.add_argument("--jobs", type=int, default=1, metavar="J",
                    help="parallel processes (-1 = all cores; default 1)")
    ps.add_argument("--json", dest="json_out", default=None, metavar="OUT",
                    help="write every setting and run record to OUT")
    ps.add_argument("--only", default=None, metavar="LIST",
                    help="comma-separated draw indices to run (reproduce a finding)")
    ps.add_argument("--no-progress", action="store_true", help="no progress bar")
    return ps


def cmd_stress(args) -> int:
    """Run :func:`stress` from parsed arguments; print the table; 0 if nothing went wrong."""
    if args.json_out is not None:
        check_output_file(args.json_out, "--json")
    check_jobs(args.jobs, "--jobs")
    schemes = [s.strip() for s in str(args.schemes).split(",") if s.strip()]
    only = None
    if args.only is not None:
        try:
            only = [int(x) for x in args.only.split(",") if x.strip()]
        except ValueError:
            raise ValueError(f"--only expects comma-separated draw indices, got {args.only!r}") from None
    res = _stress.stress(args.draws, seed=args.seed, schemes=schemes, n_jobs=args.jobs,
                 progress=not args.no_progress, only=only)
    print(_stress.format_summary(res))
    if args.json_out:
        write_result(args.json_out, jsonable(res), "--json")
        print(f"wrote {args.json_out}")
    t = res["summary"]["total"]
    return 0 if t["infeasible"] == t["crashes"] == t["falls"] == 0 else 1
