"""Command line: ``python -m thzuur_lib {params,run,reproduce,stress} ...``.

``params`` and ``run`` are here; ``reproduce`` and ``stress``, which drive
the experiments of :mod:`thzuur_lib.reproduce`, are in
:mod:`thzuur_lib.cli.experiments`.

Bad input exits with status 2 and a one-line message on stderr, before any
computation: output paths are checked first (:func:`check_output_file`,
:func:`check_output_dir`), then every parameter, coordinate and
environment variable.  Warnings about accepted input (users outside the
drop ring, more ``--jobs`` than cores) are printed as one ``warning:`` line
each.  Result files are written atomically (:func:`write_result`); one that
cannot be written after all is one line, and the results are saved
elsewhere first.  Ctrl-C at any moment ends every command with one line and
status 130 (:mod:`thzuur_lib.interrupt`).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import warnings
from pathlib import Path

from .. import interrupt
from .. import schemes as _schemes
from ..geometry import check_users, load_ue_file, parse_drop, user_positions
from ..params import Params

__all__ = ["main", "build_parser", "check_output_file", "check_output_dir", "check_jobs",
           "write_result", "add_reproduce_parser", "cmd_reproduce", "add_stress_parser",
           "cmd_stress"]

PROG = "python -m thzuur_lib"


def _probe_writable(folder: Path, what: str) -> None:
    try:
        fd, name = tempfile.mkstemp(prefix=".thzuur-probe-", dir=folder)
    except OSError as exc:
        raise ValueError(f"{what}: cannot write in {folder} ({exc.strerror or exc})") from None
    os.close(fd)
    os.unlink(name)


def check_output_file(path, flag: str = "--json") -> Path:
    """Check, before any computation, that a result file can be written at ``path``.

    The folder must exist and be writable, and ``path`` must not be a
    folder; a symbolic link is followed (a broken one is refused);
    ``ValueError`` (one line) otherwise.  Nothing is created.
    """
    p = Path(path)
    what = f"{flag} {path}"
    if str(path).strip() == "":
        raise ValueError(f"{flag} needs a file name")
    if p.is_dir():
        raise ValueError(f"{what} is a directory; give a file name")
    if p.is_symlink() and not p.exists():
        raise ValueError(f"{what} is a broken symbolic link (to {os.readlink(p)}); remove it "
                         "or give another file name")
    real = Path(os.path.realpath(p))
    if real.exists() and not real.is_file():   # a device or a pipe: written directly
        if not os.access(real, os.W_OK):
            raise ValueError(f"{what}: not writable")
        return p
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.exists():
        raise ValueError(f"{what}: the folder {parent} does not exist")
    if not parent.is_dir():
        raise ValueError(f"{what}: {parent} is not a folder")
    if p.exists() and not os.access(p, os.W_OK):
        raise ValueError(f"{what}: the file exists and is not writable")
    _probe_writable(real.parent, what)
    return p


def write_result(path, payload, flag: str = "--json") -> None:
    """Write ``payload`` as JSON to ``path`` atomically (the old file or the new one, never half).

    If the write fails anyway (a full disk, a file system gone read-only),
    the JSON is saved to a new file in the system's temporary folder and a
    one-line ``ValueError`` names both, so no computed result is lost.
    """
    from ..reproduce.cache import write_atomic
    text = json.dumps(payload, indent=1)
    try:
        write_atomic(path, text)
    except OSError as exc:
        why = exc.strerror or str(exc)
        try:
            fd, saved = tempfile.mkstemp(prefix="thzuur-results-", suffix=".json")
            with os.fdopen(fd, "w") as fh:
                fh.write(text)
            kept = f"the results are saved in {saved} instead"
        except OSError:
            kept = "they could not be saved elsewhere either (they are printed above)"
        raise ValueError(f"{flag} {path}: cannot write the file ({why}); {kept}") from None


def check_jobs(n_jobs: int, flag: str = "--jobs") -> int:
    """``--jobs``: a positive integer or -1 (all cores); more than the cores gets a warning."""
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, int) or n_jobs == 0 or n_jobs < -1:
        raise ValueError(f"{flag} must be a positive integer or -1, got {n_jobs}")
    cores = os.cpu_count() or 1
    if n_jobs > cores:
        warnings.warn(f"{flag} {n_jobs} is more than the {cores} core(s) of this machine; the "
                      f"runs will share them and take longer each (-1 uses every core)",
                      UserWarning, stacklevel=2)
    return n_jobs


def check_output_dir(path, flag: str = "--out") -> Path:
    """Create the output folder ``path`` (parents too) and check it is writable,
    before any computation; ``ValueError`` (one line) if it cannot be."""
    p = Path(path)
    what = f"{flag} {path}"
    if str(path).strip() == "":
        raise ValueError(f"{flag} needs a folder name")
    if p.exists() and not p.is_dir():
        raise ValueError(f"{what} exists and is not a directory")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"{what}: cannot create the folder ({exc.strerror or exc})") from None
    _probe_writable(p, what)
    return p


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, status 2
        self.exit(2, f"{self.prog}: error: {message}\n")


def _parse_sets(items) -> dict:
    out = {}
    for item in items or []:
        if "=" not in item:
            raise ValueError(f"--set expects name=value, got {item!r}")
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def _params_from(args) -> Params:
    return Params().with_strings(_parse_sets(args.set))


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="python -m thzuur_lib",
                description="THz untrusted-UAV-relay MSEE model and algorithms "
                            "(Mamaghani & Hong, IEEE TVT 2022).")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    pp = sub.add_parser("params", help="print every parameter, derived ones included")
    pp.add_argument("--set", action="append", metavar="NAME=VALUE", help="change a parameter")
    pp.add_argument("--json", action="store_true", help="print JSON")

    pr = sub.add_parser("run", help="run one scheme and report its MSEE")
    pr.add_argument("--scheme", required=True,
                    help="scheme name: " + ", ".join(_schemes.scheme_names()) + " (or 'all')")
    g = pr.add_mutually_exclusive_group()
    g.add_argument("--drop", default=None, help="drop of users: 'paper' (default) or a seed")
    g.add_argument("--seed", type=int, default=None, help="seed of a random drop (integer >= 0)")
    g.add_argument("--ue-file", default=None, help='JSON {"ue": [[x, y], ...]} in metres')
    pr.add_argument("--set", action="append", metavar="NAME=VALUE", help="change a parameter")
    pr.add_argument("--json", dest="json_out", default=None, metavar="OUT", help="write results to OUT")
    pr.add_argument("--no-progress", action="store_true", help="no progress bar")

    add_reproduce_parser(sub)
    add_stress_parser(sub)
    add_bound_parser(sub)
    return p


def _cmd_params(args) -> int:
    params = _params_from(args)
    d = params.to_dict(derived=True)
    if args.json:
        print(json.dumps(d, indent=2))
    else:
        for k, v in d.items():
            unit = Params.UNITS.get(k, "")
            tag = "  (derived)" if k in Params.DERIVED else ""
            print(f"{k:>14} = {v!r} {unit}{tag}")
    return 0


def _print_result(res) -> None:
    m = res.metrics
    print(f"scheme {res.scheme}: MSEE = {m.msee:.4f} Mbit/J, MASR = {m.masr:.4f} bps/Hz, "
          f"AFPC = {m.afpc:.2f} W, wall {res.wall_s:.2f} s, "
          f"{len(res.msee_history) - 1} iteration(s)")
    print("  ASR per user (bps/Hz): " + ", ".join(f"{a:.4f}" for a in m.asr))
    print("  " + str(res.report).replace("\n", "\n  "))


def _users_for_run(args, params: Params):
    """``(params, ue)`` from ``--drop`` / ``--seed`` / ``--ue-file``.

    With ``--ue-file`` and no ``--set K=...``, K is the number of users in
    the file; with both, they must agree.
    """
    if args.ue_file is None:
        drop = parse_drop(args.seed if args.seed is not None else args.drop)
        # the drop's users through the same check as a file's (a gain that underflows)
        return params, check_users(params, user_positions(params, drop=drop))
    coords = load_ue_file(args.ue_file)
    n = int(coords.shape[0])
    if "K" in _parse_sets(args.set):
        if n != params.K:
            raise ValueError(f"--ue-file {args.ue_file} has {n} user(s) but --set K={params.K}; "
                             f"drop --set K (K is then taken from the file) or make them agree")
    else:
        params = params.replace(K=n)
    return params, user_positions(params, coords=coords)


def _cmd_run(args) -> int:
    if args.json_out is not None:
        check_output_file(args.json_out, "--json")
    params = _params_from(args)
    params, ue = _users_for_run(args, params)
    names = _schemes.scheme_names() if args.scheme == "all" else [args.scheme]
    for n in names:
        if n not in _schemes.SCHEMES:
            raise ValueError(f"unknown scheme {n!r}; choose one of "
                             f"{', '.join(_schemes.scheme_names())} or 'all'")
    _schemes.default_mi_jobs()            # $THZUUR_MI_JOBS read (and refused) before any run
    results = []
    for n in names:
        res = _schemes.run_scheme(n, params, ue, progress=not args.no_progress)
        _print_result(res)
        results.append(res)
    if args.json_out:
        payload = results[0].to_json() if len(results) == 1 else {
            "schemes": {r.scheme: r.to_json() for r in results}}
        write_result(args.json_out, payload, "--json")
        print(f"wrote {args.json_out}")
    return 0 if all(r.report.feasible for r in results) else 1


def _one_line_warning(message, category, filename, lineno, file=None, line=None):
    text = " ".join(str(message).split())
    print(f"{PROG}: warning: {text}", file=sys.stderr if file is None else file)


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())


def main(argv=None) -> int:
    """Run one command; its exit status (0, 1 a result that fails, 2 bad input, 130 Ctrl-C).

    SIGINT is recorded while the command runs (:func:`thzuur_lib.interrupt.recording_sigint`),
    so an interrupt that a library swallowed still ends the command with 130.
    """
    command = None
    with interrupt.recording_sigint():
        try:
            parser = build_parser()
            args = parser.parse_args(argv)
            command = args.command
            with warnings.catch_warnings():  # restores the filters and showwarning on exit
                warnings.simplefilter("default")
                warnings.showwarning = _one_line_warning  # accepted-input warnings: one line each
                if command == "params":
                    rc = _cmd_params(args)
                elif command == "reproduce":
                    rc = cmd_reproduce(args)
                elif command == "stress":
                    rc = cmd_stress(args)
                elif command == "bound":
                    rc = cmd_bound(args)
                else:
                    rc = _cmd_run(args)
            interrupt.check()    # an interrupt that a library swallowed
            return rc
        except ValueError as exc:  # includes NoCyclicPathError
            print(f"{PROG}: error: {_one_line(exc)}", file=sys.stderr)
            return 2
        except OSError as exc:     # a file the checks could not foresee: one line, its name
            name = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
            print(f"{PROG}: error: {name}{exc.strerror or _one_line(exc)}", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            kept = ("; finished runs are kept in the cache, run it again to resume"
                    if command == "reproduce" else "")
            print(f"{PROG}: interrupted{kept}", file=sys.stderr)
            return 130


from .experiments import (add_reproduce_parser, add_stress_parser, cmd_reproduce,  # noqa: E402
                          cmd_stress)
from .bound import add_bound_parser, cmd_bound  # noqa: E402
