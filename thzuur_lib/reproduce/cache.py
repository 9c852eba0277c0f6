"""The disk cache of runs, keyed by the inputs and by the core's sources.

:func:`run_cached` keeps one JSON file per run (``RunResult.to_json()``) in
``$THZUUR_CACHE`` or ``.cache/thzuur`` under the repository root, keyed by
the scheme, every parameter, the users' coordinates,
``thzuur_lib.__version__`` and :func:`source_hash`.

:func:`source_hash` covers exactly the core: the modules that ``import
thzuur_lib`` reaches (:func:`core_modules`, found by following the
package's own import statements from its ``__init__.py``, those inside
functions too).  Presentation, experiments and the command line live in
subpackages the core never imports, so a change there keeps every cached
run, and a change to the model, a bound, a block or an algorithm invalidates
them all.  No list of files to skip is kept by hand.

Each file is written atomically and carries a SHA-256 of its content; a
damaged file, one without a checksum, or one whose figures (MSEE, MASR,
AFPC, feasibility) its own design does not give when evaluated again, is
reported (:class:`CacheCorruptionWarning`), moved aside and recomputed,
never used.
The checksum protects against damage (a truncated or half-copied file, a
flipped bit, an edit by mistake), not against an attacker: anyone who can
write the cache folder can recompute it, or edit the code that checks it.
A keyed checksum (HMAC) with the key in the same folder would stop no one
who can write there; with the key elsewhere it would protect a cache shared
with people who may write it but not read the key, which the file system's
permissions already decide more simply.  The library does not use one.
"""
from __future__ import annotations

import ast
import functools
import hashlib
import json
import os
import tempfile
import warnings
from pathlib import Path

import numpy as np

from ..params import Params
from .experiments import Job, check_job

__all__ = ["core_modules", "source_hash", "default_cache_dir", "cache_key", "run_cached",
           "lookup", "jsonable", "CacheCorruptionWarning", "write_atomic"]

_PACKAGE = Path(__file__).resolve().parent.parent  # thzuur_lib/


def _module_file(parts: list) -> Path | None:
    """The file of module ``thzuur_lib.<parts>`` (a module or a package), if any."""
    base = _PACKAGE.joinpath(*parts)
    if base.with_suffix(".py").is_file():
        return base.with_suffix(".py")
    if (base / "__init__.py").is_file():
        return base / "__init__.py"
    return None


def _imported_files(path: Path) -> set:
    """The package files that the import statements of ``path`` name (and their packages)."""
    package = [_PACKAGE.name, *path.relative_to(_PACKAGE).parent.parts]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = package[:len(package) - node.level + 1] if node.level else []
            mod = ".".join(base + ([node.module] if node.module else []))
            names = [mod] + [f"{mod}.{a.name}" for a in node.names]  # "from . import x": a module
        else:
            continue
        for name in names:
            parts = name.split(".")
            if parts[0] != _PACKAGE.name:
                continue
            for i in range(1, len(parts) + 1):  # a module imports its packages first
                f = _module_file(parts[1:i])
                if f is not None:
                    found.add(f)
    return found


def core_modules() -> list:
    """The core's source files: everything ``thzuur_lib/__init__.py`` imports, transitively.

    Returns
    -------
    list of Path
        Sorted; ``thzuur_lib/__init__.py`` included.
    """
    todo, seen = [_PACKAGE / "__init__.py"], set()
    while todo:
        f = todo.pop()
        if f in seen:
            continue
        seen.add(f)
        todo += sorted(_imported_files(f) - seen)
    return sorted(seen)


@functools.lru_cache(maxsize=None)
def source_hash() -> str:
    """SHA-256 of the core's sources (:func:`core_modules`), path and content of each."""
    h = hashlib.sha256()
    for path in core_modules():
        h.update(str(path.relative_to(_PACKAGE)).encode())
        h.update(b"\0")
        h.update(path.read_bytes())
        h.update(b"\0")
    return h.hexdigest()

def default_cache_dir() -> Path:
    """``$THZUUR_CACHE`` or ``<repository root>/.cache/thzuur``."""
    env = os.environ.get("THZUUR_CACHE", "").strip()
    if env:
        return Path(env)
    return _PACKAGE.parent / ".cache" / "thzuur"


def jsonable(x):
    """``x`` with numpy arrays and scalars made plain JSON types (others by ``repr``)."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, (np.bool_,)):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.floating):
        return float(x)
    if x is None or isinstance(x, (bool, int, float, str)):
        return x
    return repr(x)


def cache_key(scheme: str, params: Params, ue) -> str:
    """Hex key of one run: scheme, every parameter, users, version, source hash."""
    from .. import __version__
    payload = {"scheme": scheme, "params": params.to_dict(derived=False),
               "ue": np.asarray(ue, dtype=float).round(12).tolist(),
               "version": __version__, "source": source_hash()}
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def _cache_path(cache_dir: Path, scheme: str, key: str) -> Path:
    return Path(cache_dir) / scheme / f"{key}.json"


def _resolve_job(job_or_scheme, params=None, drop="paper") -> Job:
    if isinstance(job_or_scheme, Job):
        return job_or_scheme
    if params is None:
        raise ValueError("run_cached needs params when given a scheme name")
    return Job(str(job_or_scheme), params, drop)


class CacheCorruptionWarning(UserWarning):
    """A cache file could not be read back intact; it is set aside and recomputed."""


_CHECKSUM = "_sha256"  # stored beside the run's fields, never returned


def _digest(data: dict) -> str:
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()


def write_atomic(path, text: str, sync: bool = True) -> None:
    """Write ``text`` to ``path`` atomically: a reader sees the old file or the new one.

    A unique temporary file in the folder of the file ``path`` names (through
    symbolic links), flushed to disk (``sync``), then ``os.replace``; the
    temporary file is removed if anything fails or the process is interrupted.
    A path that is not a regular file (``/dev/stdout``, a pipe) is written
    directly.  The new file gets the old one's permissions, or the umask's.
    """
    target = Path(os.path.realpath(path))
    if target.exists() and not target.is_file():
        with open(target, "w") as fh:
            fh.write(text)
        return
    if target.exists():
        mode = target.stat().st_mode & 0o7777
    else:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
            fh.flush()
            if sync:
                os.fsync(fh.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def _write_entry(path: Path, data: dict) -> None:
    """Write one cache file, with its checksum, atomically (:func:`write_atomic`):
    a reader sees either no file or a whole one, never a half-written one,
    whether the writer is killed (SIGINT, SIGKILL) or two writers race on one
    key."""
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = dict(data)
    payload[_CHECKSUM] = _digest(data)
    write_atomic(path, json.dumps(payload))


def _read_entry(path: Path, key: str) -> dict | None:
    """One cache file's run, or ``None`` if absent or damaged.

    A damaged file (not JSON, not a run, another run's key, no checksum, or
    a checksum that does not match its content) is reported with a
    :class:`CacheCorruptionWarning`, moved aside to ``<name>.corrupt`` (so the
    report is made once and the evidence kept) and treated as absent, so the
    run is recomputed.
    """
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        return None
    except OSError as exc:
        problem = f"cannot be read ({exc})"
    else:
        problem = None
        try:
            data = json.loads(raw.decode("utf-8"))
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            problem = f"is not valid JSON ({exc})"
        else:
            if not isinstance(data, dict):
                problem = "does not hold a run"
            elif data.get("cache_key") != key:
                problem = f"holds key {data.get('cache_key')!r}, not {key!r}"
            elif _CHECKSUM not in data:
                problem = "has no checksum"
            elif data.pop(_CHECKSUM) != _digest(data):
                problem = "fails its checksum"
            elif not {"scheme", "msee_mbit_per_joule", "feasible"} <= set(data):
                problem = "lacks the fields of a run"
            else:
                problem = _figures_mismatch(data)
                if problem is None:
                    return data
    aside = path.with_name(path.name + ".corrupt")
    try:
        os.replace(path, aside)
        where = f"; moved to {aside.name}"
    except OSError:
        where = ""
    warnings.warn(f"cache file {path} {problem}{where}; recomputing that run",
                  CacheCorruptionWarning, stacklevel=3)
    return None


#: The stored figures that :func:`_figures_mismatch` evaluates again from the stored design.
_CHECKED_FIGURES = ("msee_mbit_per_joule", "masr_bps_per_hz", "afpc_w")


def _figures_mismatch(data: dict) -> str | None:
    """Why a run's stored figures disagree with its own design, or ``None``.

    The checksum shows that a file is whole, not that it is right: an entry
    edited with its checksum recomputed would pass it.  So the figures a
    reader of the cache uses (MSEE, MASR, AFPC and the C1 to C14 verdict) are
    evaluated again from the stored design, parameters and users with the
    exact formulas, and must agree (relative 1e-9).  What the design alone
    cannot show (the iteration history, the records) is not checked.
    """
    from ..schemes import RunResult
    try:
        res = RunResult.from_json(data)
    except Exception as exc:  # an unreadable design is damage too
        return f"holds a design that cannot be evaluated ({type(exc).__name__}: {exc})"
    fresh = {**res.metrics.to_dict(), "feasible": bool(res.report.feasible)}
    for name in _CHECKED_FIGURES:
        stored, now = data.get(name), fresh[name]
        if not isinstance(stored, (int, float)) or not np.isclose(stored, now, rtol=1e-9,
                                                                 atol=0.0, equal_nan=True):
            return f"says {name} = {stored!r}, but its design gives {now!r}"
    if bool(data["feasible"]) != fresh["feasible"]:
        return f"says feasible = {data['feasible']!r}, but its design gives {fresh['feasible']!r}"
    return None


def lookup(job: Job, cache_dir) -> tuple[str, Path, dict | None]:
    """``(key, path, run or None)`` of ``job`` in ``cache_dir``."""
    key = cache_key(job.scheme, job.params, job.ue())
    path = _cache_path(Path(cache_dir), job.scheme, key)
    return key, path, _read_entry(path, key)


def run_cached(scheme, params: Params | None = None, drop="paper", cache_dir=None,
               progress: bool = False) -> dict:
    """Run ``scheme`` on ``params`` and a drop, or read the run from the disk cache.

    Parameters
    ----------
    scheme : str or Job
    params : Params
        Ignored when ``scheme`` is a :class:`Job`.
    drop : "paper" or int
        The users: the paper's drop or the seed of a random drop.
    cache_dir : path, optional
        Default :func:`default_cache_dir`.

    Returns
    -------
    dict
        ``RunResult.to_json()`` plus ``drop``, ``cache_key``, ``version`` and
        ``source_hash``, and an unstored ``cache_hit`` (bool).  A second call
        with the same inputs reads the file and runs nothing.
    """
    from .. import __version__
    from .. import schemes as _schemes
    job = _resolve_job(scheme, params, drop)
    check_job(job)
    cache_dir = default_cache_dir() if cache_dir is None else Path(cache_dir)
    key, path, data = lookup(job, cache_dir)
    if data is not None:
        data["cache_hit"] = True
        return data
    ue = job.ue()
    # MSEE-MI picks its own number of processes (one inside a loky worker,
    # see schemes.default_mi_jobs), so parallel runs do not nest pools
    res = _schemes.run_scheme(job.scheme, job.params, ue, progress=progress)
    data = jsonable(res.to_json())
    data.update({"drop": job.drop, "cache_key": key, "version": __version__,
                 "source_hash": source_hash()})
    _write_entry(path, data)  # atomic: killed or parallel writers never leave half a file
    data = json.loads(json.dumps(data))  # same types whether fresh or cached
    data["cache_hit"] = False
    return data
