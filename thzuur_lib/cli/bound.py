"""``python -m thzuur_lib bound``: certified upper bounds on the MSEE and the schemes' gap.

The schemes run through the run cache (:func:`thzuur_lib.reproduce.cache.run_cached`),
so a second call costs only the bounds; their designs are evaluated again
with the exact formulas and checked against C1 to C14 before they are compared.
"""
from __future__ import annotations

from ..geometry import check_users, parse_drop, user_positions

__all__ = ["add_bound_parser", "cmd_bound"]

DEFAULT_SCHEMES = ("msee-seq", "msee-mi")


def add_bound_parser(subparsers):
    """Add ``bound`` to the command line's subparsers; returns the parser."""
    pb = subparsers.add_parser(
        "bound", help="certified upper bounds on the optimal MSEE, and the schemes' gap to them")
    g = pb.add_mutually_exclusive_group()
    g.add_argument("--drop", default=None, help="drop of users: 'paper' (default) or a seed")
    g.add_argument("--seed", type=int, default=None, help="seed of a random drop (integer >= 0)")
    pb.add_argument("--set", action="append", metavar="NAME=VALUE", help="change a parameter")
    pb.add_argument("--schemes", default=",".join(DEFAULT_SCHEMES), metavar="LIST",
                    help="comma-separated schemes to compare (default msee-seq,msee-mi; "
                         "'' for none)")
    pb.add_argument("--cell", type=float, default=0.5, metavar="H",
                    help="cell size of the path bounds, m (default 0.5)")
    pb.add_argument("--no-path", action="store_true",
                    help="only the bounds that ignore the path (fast)")
    pb.add_argument("--cache", default=None, metavar="DIR",
                    help="run cache directory (default $THZUUR_CACHE or .cache/thzuur)")
    pb.add_argument("--json", dest="json_out", default=None, metavar="OUT",
                    help="write the bounds and gaps to OUT")
    pb.set_defaults(func=cmd_bound)
    return pb


#: Smallest cell side of the path bounds (m): cells x moves grow as 1/h^4.
MIN_CELL = 0.25


def cmd_bound(args) -> int:
    """Print the chain of bounds, each scheme's MSEE and its certified gap; 0 on success."""
    from .. import schemes as _schemes
    from ..optimality import certified_bounds, fixed_path_bound
    from ..reproduce.cache import run_cached
    from ..reproduce.experiments import Job
    from . import _params_from, check_output_dir, check_output_file, write_result

    if args.json_out is not None:
        check_output_file(args.json_out, "--json")
    if args.cache:
        check_output_dir(args.cache, "--cache")
    if not args.cell > 0:
        raise ValueError(f"--cell must be a length > 0 m, got {args.cell!r}")
    params = _params_from(args)
    if not MIN_CELL <= args.cell <= params.R2:
        raise ValueError(f"--cell must be in [{MIN_CELL}, R2 = {params.R2:g}] m, got {args.cell!r}: "
                         "the path bounds' work grows as 1/h^4 (16 times the default's at "
                         f"{MIN_CELL} m)")
    drop = parse_drop(args.seed if args.seed is not None else args.drop)
    ue = check_users(params, user_positions(params, drop=drop))
    names = [s.strip() for s in str(args.schemes).split(",") if s.strip()]
    for n in names:
        if n not in _schemes.SCHEMES:
            raise ValueError(f"unknown scheme {n!r}; choose from {', '.join(_schemes.scheme_names())}")
    runs = {}
    for n in names:
        res = _schemes.RunResult.from_json(run_cached(Job(n, params, drop), cache_dir=args.cache))
        if not res.report.feasible:
            raise ValueError(f"{n}'s design fails {', '.join(res.report.failed())}; not compared")
        runs[n] = res
    rep = certified_bounds(params, ue, h=args.cell, path=not args.no_path)
    rep.designs = {n: r.metrics.msee for n, r in runs.items()}
    print(f"certified upper bounds on the optimal MSEE (drop {drop}, c3_mode {params.c3_mode}, "
          f"N = {params.N}, K = {params.K}; {rep.wall_s:.1f} s)")
    for b in rep.bounds:
        print(f"  {b.name:>12}  {b.msee:8.3f} Mbit/J   {b.title}")
    fixed = {}
    for n, r in runs.items():
        fb = fixed_path_bound(params, ue, r.design)
        fixed[n] = fb
        print(f"  {n:>12}: MSEE {r.metrics.msee:.3f} Mbit/J, within {100 * rep.gap(n):.2f} % of "
              f"the best bound ({rep.best.name}); on its own trajectory within "
              f"{100 * (fb.msee / r.metrics.msee - 1):.2f} % of the best schedule and powers")
    if args.json_out:
        payload = {"drop": drop, "params": params.to_dict(derived=False), **rep.to_dict(),
                   "fixed_path": {n: b.to_dict() for n, b in fixed.items()}}
        write_result(args.json_out, payload, "--json")
        print(f"wrote {args.json_out}")
    return 0
