"""Sweeps: many closed-loop runs in one call, on every core or on a Dask cluster.

:func:`sweep` varies fields of a base :class:`~encoder_ctrl.SimConfig` by
their dotted names (``controller.error_pole``, ``plant.friction.coulomb``)
over a Cartesian ``grid``, a list of ``samples`` (or a
:func:`random_design`) and encoder ``seeds``, runs every configuration in
the Rust core for its ``duration`` keeping no step record, and returns one
row per run: the varied fields, then every metric of
:meth:`SimResult.metrics`, ``steps`` and ``error``.

* A run's changes apply as :meth:`SimConfig.update` applies them (one
  implementation): an unset ``controller.nominal`` starts from the plant's
  friction as the run leaves it, other unset sections from their defaults.
* Every name, type and value is checked before anything runs, in the same
  call into the core that runs them: an unknown field or a value out of
  range is refused with :class:`~encoder_ctrl.ConfigError` (a
  ``ValueError``) naming the field and the run, also as its ``path`` and
  ``run``; a value of the wrong type with a ``TypeError`` naming the field.
* A run that fails (the loop went unstable) fails its own row only: NaN
  metrics, its message in ``error``.
* Deterministic: a run depends on its configuration only, so its metrics are
  bit-identical whatever the thread count, the order, or the executor.
* ``executor=None`` runs in this process on a rayon pool (``threads``, default
  every core) with the GIL released; a ``dask.distributed.Client`` sends
  chunks of configurations to its workers, each running the same batch call,
  and gathers the same frame (``pip install 'encoder_ctrl[dask]'``). A sweep
  stopped on the client (Ctrl-C, an exception of ``progress``) cancels its
  queued tasks and sets a ``distributed.Event`` that its running tasks look
  at every 0.1 s (``STOP_POLL_SECONDS``) between chunks of steps, so the workers
  stop too.
"""

from __future__ import annotations

import copy
import dataclasses
import itertools
import math
import pickle
import time
import uuid
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from encoder_ctrl import _core
from encoder_ctrl.config import (
    _CLASSES,
    KINDS,
    MAX_RUN_STEPS,
    SimConfig,
    _apply_paths,
    _export,
    _PathError,
    _Section,
    _user_path,
    _value,
    check_run_length,
)

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["heat_map", "metric_names", "random_design", "sweep"]

Progress = Callable[[int], object]

#: Most seeds given as a count (``seeds=n``): each is a run.
MAX_SEED_COUNT = 10**7


def metric_names() -> list[str]:
    """The metric columns of a sweep, in order (those of :meth:`SimResult.metrics`)."""
    return list(_core.batch_metric_names())


# ---------------------------------------------------------------- dotted fields


def _apply_row(base: Any, row: Mapping[str, Any], index: int) -> Any:
    """``base`` with the changes of run ``index`` applied by dotted path, as
    :meth:`SimConfig.update` applies them. A path that leads to no field is
    refused with ``ConfigError`` (a ``ValueError``) naming the path, the
    section's fields and the run."""
    for path in row:
        if not isinstance(path, str) or not path:
            raise TypeError(f"sweep: field names must be dotted strings, got {path!r}")
    try:
        return _apply_paths(base, row)
    except _PathError as e:
        if e.annotation is not None:
            reason = f"{e.done}{e.keys[0]} is a value, not a section"
        else:
            where = e.done.rstrip(".") or "the configuration"
            reason = f"{where} has no field {e.keys[0]!r} (its fields: {', '.join(e.fields)})"
        err = _core.ConfigError(f"sweep: unknown field {e.full!r}: {reason}")
        err.path, err.reason, err.run = e.full, reason, index
        raise err from None


def _check_kinds(config: Any, paths: Iterable[str]) -> None:
    """Refuse a varied field that the chosen kind of its section does not use."""
    for path in paths:
        parts = path.split(".")
        if parts[0] in KINDS and len(parts) > 1 and parts[1] != "kind":
            kind = getattr(config, parts[0]).kind
            spec = KINDS[parts[0]].get(kind)
            if spec is None:
                continue  # the core names the unknown kind
            own = [f["name"] for f in spec["section"]["fields"]]
            if parts[1] not in own:
                raise ValueError(
                    f"sweep: field {path!r} is not used by {parts[0]} kind {kind!r} "
                    f"(its fields: {', '.join(own)})"
                )


def _get_path(config: Any, path: str) -> Any:
    value = config
    for name in path.split("."):
        value = getattr(value, name, None)
    return _plain(value)


def _plain(value: Any) -> Any:
    return list(value) if isinstance(value, tuple) else value


# ---------------------------------------------------------------- designs


def random_design(
    ranges: Mapping[str, tuple[float, float]],
    n: int,
    *,
    seed: int | np.random.SeedSequence = 0,
    log: Iterable[str] = (),
) -> list[dict[str, float]]:
    """``n`` samples drawn uniformly within ``ranges`` (``{field: (low, high)}``),
    for ``sweep(samples=...)``; fields named in ``log`` are drawn uniformly in
    their logarithm (``0 < low``).

    Reproducible: the draws come from ``numpy.random.default_rng`` seeded by
    ``seed`` (an int or a ``numpy.random.SeedSequence``; pass
    ``SeedSequence(entropy).spawn(k)[i]`` for independent designs).
    """
    if not isinstance(ranges, Mapping) or not ranges:
        raise TypeError(f"random_design: ranges must be a non-empty mapping, got {ranges!r}")
    if not isinstance(n, (int, np.integer)) or isinstance(n, bool) or n < 1:
        raise ValueError(f"random_design: n must be an integer >= 1, got {n!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer, np.random.SeedSequence)):
        raise TypeError(f"random_design: seed must be an int or a SeedSequence, got {seed!r}")
    if not isinstance(seed, np.random.SeedSequence) and not 0 <= int(seed) < 2**128:
        raise ValueError(f"random_design: seed must be an integer >= 0, got {seed!r}")
    for name in ranges:
        _check_name("random_design: ranges", name)
    if isinstance(log, (str, bytes)):
        raise TypeError(f"random_design: log must be a list of field names, got {log!r}")
    logs = set(log)
    unknown = logs - set(ranges)
    if unknown:
        raise ValueError(f"random_design: log names fields not in ranges: {sorted(unknown)}")
    lows, highs = [], []
    for name, bounds in ranges.items():
        pair = list(bounds) if isinstance(bounds, (Sequence, np.ndarray)) else None
        if (
            isinstance(bounds, (str, bytes))
            or pair is None
            or len(pair) != 2
            or not all(
                isinstance(b, (int, float, np.integer, np.floating))
                and not isinstance(b, (bool, np.bool_))
                for b in pair
            )
        ):
            raise TypeError(
                f"random_design: ranges[{name!r}] must be (low, high), two real numbers "
                f"(not strings or bools), got {bounds!r}"
            )
        low, high = (float(b) for b in pair)
        if not (math.isfinite(low) and math.isfinite(high) and low <= high):
            raise ValueError(
                f"random_design: ranges[{name!r}] must be finite with low <= high, got {bounds!r}"
            )
        if name in logs:
            if low <= 0:
                raise ValueError(
                    f"random_design: ranges[{name!r}] must be > 0 to draw in log, got {bounds!r}"
                )
            low, high = math.log(low), math.log(high)
        lows.append(low)
        highs.append(high)
    ss = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(int(seed))
    u = np.random.default_rng(ss).random((int(n), len(lows)))
    values = np.asarray(lows) + u * (np.asarray(highs) - np.asarray(lows))
    is_log = np.array([name in logs for name in ranges])
    values[:, is_log] = np.exp(values[:, is_log])
    names = list(ranges)
    return [dict(zip(names, row)) for row in values.tolist()]


def _check_name(where: str, name: object) -> None:
    """Refuse a field name that is not a non-empty dotted string."""
    if not isinstance(name, str) or not name:
        context, _, part = where.partition(": ")
        raise TypeError(
            f"{context}: field names must be dotted strings ('controller.error_pole'), "
            f"got {name!r} (in {part})"
        )


def _design(
    grid: Mapping[str, Sequence[Any]] | None,
    samples: Sequence[Mapping[str, Any]] | pd.DataFrame | None,
    seeds: int | Sequence[int] | None,
) -> tuple[list[str], list[dict[str, Any]], list[str]]:
    """The varied names, one dict of changes per run, and the grid's names."""
    grid_rows: list[dict[str, Any]] = [{}]
    grid_names: list[str] = []
    if grid is not None:
        if not isinstance(grid, Mapping):
            raise TypeError(f"sweep: grid must be a mapping of field -> values, got {grid!r}")
        axes = []
        for name, values in grid.items():
            _check_name("sweep: grid", name)
            if isinstance(values, np.ndarray):
                values = values.tolist()
            if isinstance(values, (str, bytes)) or not isinstance(values, Sequence):
                raise TypeError(f"sweep: grid[{name!r}] must be a list of values, got {values!r}")
            if len(values) == 0:
                raise ValueError(f"sweep: grid[{name!r}] must hold at least one value")
            axes.append(list(values))
            grid_names.append(name)
        grid_rows = [dict(zip(grid_names, combo)) for combo in itertools.product(*axes)]
    sample_rows: list[dict[str, Any]] = [{}]
    if samples is not None:
        if hasattr(samples, "to_dict") and hasattr(samples, "columns"):
            samples = samples.to_dict("records")
        if isinstance(samples, (str, bytes, Mapping)) or not isinstance(samples, Sequence):
            raise TypeError(
                f"sweep: samples must be a list of dicts (see random_design), got {samples!r}"
            )
        if len(samples) == 0:
            raise ValueError("sweep: samples must hold at least one sample")
        for i, s in enumerate(samples):
            if not isinstance(s, Mapping):
                raise TypeError(f"sweep: samples[{i}] must be a dict of field -> value, got {s!r}")
            for name in s:
                _check_name(f"sweep: samples[{i}]", name)
        sample_rows = [dict(s) for s in samples]
    seed_rows: list[dict[str, Any]] = [{}]
    if seeds is not None:
        if isinstance(seeds, (int, np.integer)) and not isinstance(seeds, bool):
            if not 1 <= seeds <= MAX_SEED_COUNT:
                raise ValueError(
                    f"sweep: seeds as a count must be in [1, {MAX_SEED_COUNT}] "
                    f"(or give a list of seeds), got {seeds!r}"
                )
            seeds = range(int(seeds))
        if isinstance(seeds, np.ndarray):
            seeds = seeds.tolist()
        if isinstance(seeds, (str, bytes, bool)) or not isinstance(seeds, Sequence) or not seeds:
            raise TypeError(f"sweep: seeds must be an int n or a list of ints, got {seeds!r}")
        for s in seeds:
            if isinstance(s, bool) or not isinstance(s, (int, np.integer)):
                raise TypeError(f"sweep: seeds must be integers, got {s!r}")
            if not -(2**63) <= s < 2**63:
                raise ValueError(f"sweep: seeds must be integers in [-2^63, 2^63), got {s!r}")
        seed_rows = [{"seed": int(s)} for s in seeds]
    rows = [{**g, **s, **e} for g, s, e in itertools.product(grid_rows, sample_rows, seed_rows)]
    names: list[str] = list(dict.fromkeys(k for r in (grid_rows[0], *sample_rows) for k in r))
    if seeds is not None:
        if "seed" in names:
            raise ValueError("sweep: give the seed in seeds or as a varied field, not both")
        names.append("seed")
    return names, rows, grid_names


def _slow_dict(base: Any, row: Mapping[str, Any], checked: set[tuple[str, ...]], index: int) -> Any:
    """The dict of ``base`` with run ``index``'s ``row`` applied through the
    dataclasses (names, types and kinds checked)."""
    config = _apply_row(base, row, index)
    key = (*(getattr(config, g).kind for g in KINDS), *row)
    if key not in checked:
        _check_kinds(config, row)
        checked.add(key)
    return config.to_dict()


def _annotation(base: Any, path: str) -> str | None:
    """The annotation of the field at ``path``, or ``None`` if the path does
    not lead through sections to a plain value (then the slow path decides)."""
    section = base
    parts = path.split(".")
    for i, name in enumerate(parts):
        if not isinstance(section, _Section) or name == "kind":
            return None
        by_name = {f.name: f for f in dataclasses.fields(section)}  # type: ignore[arg-type]
        if name not in by_name:
            return None
        if i == len(parts) - 1:
            annotation = str(by_name[name].type)
            return None if annotation.removesuffix(" | None") in _CLASSES else annotation
        section = getattr(section, name)
    return None


def _dicts(base: Any, rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Each run's dict for the core, checked by name and type.

    Every run's changes go through :func:`_apply_row`, the path of
    :meth:`SimConfig.update`, once per set of changed names; after that, a
    run that only changes plain values the base's dict already holds (no
    ``kind``, no section, no unset section) has them written into a copy of
    that dict along each changed path, as ``to_dict`` writes the
    configuration ``_apply_row`` gives (the tests compare the two).
    """
    checked: set[tuple[str, ...]] = set()
    base_dict = base.to_dict()
    plans: dict[str, tuple[list[str], str] | None] = {}

    def plan(path: str) -> tuple[list[str], str] | None:
        if path not in plans:
            annotation = _annotation(base, path)
            parts = path.split(".")
            node: Any = base_dict
            for name in parts[:-1]:
                node = node.get(name) if isinstance(node, dict) else None
            fits = isinstance(node, dict) and parts[-1] in node
            plans[path] = (parts, annotation) if annotation is not None and fits else None
        return plans[path]

    kinds = tuple(getattr(base, g).kind for g in KINDS)
    dicts = []
    for index, row in enumerate(rows):
        steps = [plan(path) for path in row]
        if not row or any(p is None for p in steps) or (*kinds, *row) not in checked:
            dicts.append(_slow_dict(base, row, checked, index))
            continue
        d = dict(base_dict)
        for (parts, annotation), (path, value) in zip(steps, row.items()):  # type: ignore[misc]
            node = d
            for name in parts[:-1]:
                node[name] = dict(node[name])
                node = node[name]
            node[parts[-1]] = _export(_value(value), annotation, path)
        dicts.append(d)
    return dicts


# ---------------------------------------------------------------- executors


def _run_local(dicts: list[dict[str, Any]], threads: int | None, progress: Progress) -> Any:
    return _core.run_batch(dicts, threads=threads, progress=progress)


#: Seconds between two looks of a running Dask task at its sweep's stop
#: event (a round trip to the scheduler each).
STOP_POLL_SECONDS = 0.1


class SweepStopped(RuntimeError):
    """Raised inside a Dask task whose sweep was stopped on the client
    (Ctrl-C, or an exception of its ``progress``); the client has cancelled
    the task, so nobody reads it."""


def _stop_poller(event: Any, every: float = STOP_POLL_SECONDS) -> Progress:
    """A ``progress`` for the core's batch call that raises
    :class:`SweepStopped` once ``event`` (a ``distributed.Event``) is set,
    looking at most every ``every`` seconds."""
    last = [time.monotonic()]

    def poll(done: int) -> None:
        now = time.monotonic()
        if now - last[0] < every:
            return
        last[0] = now
        if event.is_set():
            raise SweepStopped(f"sweep stopped on the client after {done} runs of this task")

    return poll


def _run_chunk(payload: bytes, threads: int, stop: str | None = None) -> dict[str, Any]:
    """One chunk on a Dask worker: the same batch call as a local sweep.

    ``payload`` is the chunk's list of dicts pickled on the client (see
    :func:`_run_dask`). ``stop`` names the sweep's ``distributed.Event``: the
    batch looks at it between its chunks of steps (through its ``progress``)
    and stops when it is set.
    """
    from encoder_ctrl import _core as core

    progress = None
    if stop is not None:
        from distributed import Event

        progress = _stop_poller(Event(stop))
    out: dict[str, Any] = core.run_batch(pickle.loads(payload), threads=threads, progress=progress)
    return out


def _is_dask_client(executor: object) -> bool:
    cls = type(executor)
    return cls.__module__.split(".")[0] == "distributed" and hasattr(executor, "map")


#: Steps a worker thread takes at most for a sweep of runs of the same
#: steps to go as one task per thread (about 3 s of the paper's runs).
_ONE_TASK_STEPS = 2e7


def _chunks_per_thread(dicts: list[dict[str, Any]], slots: int) -> int:
    """Default Dask tasks per worker thread.

    One when every run takes the same steps (then they cost about the same)
    and the sweep is short: a task costs the client, the scheduler and a
    worker a few milliseconds. Else four, so that a worker done early takes
    more and the progress bar moves during a long sweep.
    """
    first = dicts[0]
    same = all(d["duration"] == first["duration"] and d["period"] == first["period"] for d in dicts)
    steps = len(dicts) * float(first["duration"]) / float(first["period"]) / slots
    return 1 if same and steps <= _ONE_TASK_STEPS else 4


def _run_dask(
    client: Any,
    dicts: list[dict[str, Any]],
    threads: int | None,
    progress: Progress,
    chunk_size: int | None,
) -> dict[str, Any]:
    """The batch call on Dask workers, one task per chunk of ``dicts``.

    Each chunk crosses as one pickled ``bytes``: Dask walks a task's
    arguments looking for futures, on the client and again on the scheduler,
    and every value of 256 nested dicts cost it more than the pickle; the
    pickle also writes each sub-dict the runs share with the base once per
    chunk, not once per run. Results are fetched as their task ends.
    """
    from distributed import Event, as_completed

    slots = max(1, sum(client.nthreads().values()))
    if chunk_size is None:
        chunk_size = max(1, math.ceil(len(dicts) / (_chunks_per_thread(dicts, slots) * slots)))
    starts = range(0, len(dicts), chunk_size)
    payloads = [pickle.dumps(dicts[i : i + chunk_size], protocol=5) for i in starts]
    # Set when the sweep stops on the client (Ctrl-C, an exception of
    # ``progress``): the running tasks look at it and stop too, not only
    # the queued ones (which cancel() drops).
    stop = f"encoder_ctrl-sweep-stop-{uuid.uuid4().hex}"
    futures = client.map(
        _run_chunk, payloads, threads=1 if threads is None else threads, stop=stop, pure=False
    )
    index = {f.key: i for i, f in enumerate(futures)}
    parts: list[Any] = [None] * len(futures)
    try:
        done = 0
        progress(done)
        for future, part in as_completed(futures, with_results=True):
            parts[index[future.key]] = part
            done += len(part["errors"])
            progress(done)
    except BaseException:
        try:
            Event(stop, client=client).set()
        finally:
            client.cancel(futures)
        raise
    return {
        "names": parts[0]["names"],
        "metrics": np.concatenate([p["metrics"] for p in parts]),
        "steps": np.concatenate([p["steps"] for p in parts]),
        "errors": [e for p in parts for e in p["errors"]],
    }


# ---------------------------------------------------------------- the sweep


def sweep(
    base: SimConfig | None = None,
    grid: Mapping[str, Sequence[Any]] | None = None,
    samples: Sequence[Mapping[str, Any]] | pd.DataFrame | None = None,
    seeds: int | Sequence[int] | None = None,
    executor: Any = None,
    threads: int | None = None,
    *,
    progress: bool | Progress = False,
    chunk_size: int | None = None,
) -> pd.DataFrame:
    """Run ``base`` (default: the paper preset) with its fields varied; one row per run.

    Parameters
    ----------
    base
        The configuration every run starts from; each runs for ``duration``.
    grid
        ``{field: [values]}`` by dotted name: every combination runs (the
        first field varies slowest).
    samples
        A list of ``{field: value}`` (e.g. :func:`random_design`) or a
        DataFrame of them; combined with the grid, every sample at every
        grid point.
    seeds
        Run each configuration once per seed (``SimConfig.seed``: the
        encoder's edge errors): a list of ints, or ``n`` for ``0..n-1``.
    executor
        ``None`` (in this process, rayon) or a ``dask.distributed.Client``.
    threads
        Threads of the local pool (default: every core); with Dask, threads
        of each chunk's batch call on its worker (default 1: a worker runs
        one chunk per worker thread).
    progress
        ``True`` for a tqdm bar over runs, or a callable ``progress(done)``.
    chunk_size
        Configurations per Dask task (default: one task per worker thread
        when every run takes the same steps and a thread's share is short,
        under about 2e7 steps; else about four).

    Returns
    -------
    pandas.DataFrame
        The varied fields (dotted names, plus ``seed``), every metric of
        :func:`metric_names`, ``steps`` and ``error`` (``None``, or why the
        run failed; its metrics are then NaN or those of the steps done).
    """
    try:
        import pandas as pd
    except ImportError:  # pragma: no cover - pandas is in the sweep extra
        raise ImportError(
            "encoder_ctrl.sweep needs pandas: pip install 'encoder_ctrl[sweep]'"
        ) from None
    base = SimConfig.paper() if base is None else base
    if not isinstance(base, SimConfig):
        raise TypeError(f"sweep: base must be a SimConfig, got {type(base).__name__}")
    # The core bounds the count from above, before any thread starts.
    if threads is not None and (
        isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1
    ):
        raise ValueError(f"sweep: threads must be an integer >= 1 or None, got {threads!r}")
    if chunk_size is not None and (
        isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer))
    ):
        raise TypeError(f"sweep: chunk_size must be an integer >= 1, got {chunk_size!r}")
    if chunk_size is not None and chunk_size < 1:
        raise ValueError(f"sweep: chunk_size must be an integer >= 1, got {chunk_size!r}")
    dask = executor is not None and _is_dask_client(executor)
    if executor is not None and not dask:
        raise TypeError(
            "sweep: executor must be None (in-process) or a dask.distributed.Client, "
            f"got {type(executor).__name__}"
        )
    names, rows, _ = _design(grid, samples, seeds)
    dicts = _dicts(base, rows)
    if seeds is not None:
        _warn_seeds_without_effect(dicts)
    bars: list[Any] = []  # the tqdm bar, made when the runs start
    if callable(progress):
        report: Progress = progress
    else:
        from tqdm.auto import tqdm

        def report(done: int) -> None:
            if not bars:
                bars.append(tqdm(total=len(dicts), unit="run", desc="sweep", disable=not progress))
            bars[0].update(done - bars[0].n)

    try:
        if dask:  # checked here, once, before any chunk goes out
            _core.validate_configs(dicts, threads=threads)
            _check_lengths(dicts)
            out = _run_dask(executor, dicts, threads, report, chunk_size)
        else:  # every configuration checked, then run
            if any(_too_long(d) for d in dicts):
                _core.validate_configs(dicts, threads=threads)
                _check_lengths(dicts)
            out = _run_local(dicts, None if threads is None else int(threads), report)
    except _core.ConfigError as e:
        raise _at_run(e, rows) from None
    finally:
        for bar in bars:
            bar.close()
    columns: dict[str, Any] = {
        name: [row[name] if name in row else _get_path(base, name) for row in rows]
        for name in names
    }
    frame = pd.DataFrame(columns)
    metrics = pd.DataFrame(out["metrics"], columns=list(out["names"]))
    frame = pd.concat([frame, metrics], axis=1)
    frame["steps"] = out["steps"]
    frame["error"] = pd.Series(out["errors"], dtype=object)
    return frame


class SeedsWithoutEffectWarning(UserWarning):
    """``sweep(seeds=...)`` on configurations with no random element: every
    seed gives the same run."""


def _warn_seeds_without_effect(dicts: list[dict[str, Any]]) -> None:
    """Warn when no run has a random element for its seed to draw: the seed
    draws the encoder's edge errors and the noise on a differentiator's
    output, so ideal edges (``encoder.edge_tolerance = 0``) and no
    ``estimator.noise`` in every run make every seed's row the same."""
    for d in dicts:
        try:
            if float(d["encoder"]["edge_tolerance"]) != 0.0:
                return
            estimator = d["estimator"]
            if estimator.get("kind") == "differentiator" and float(estimator.get("noise", 0)):
                return
        except (TypeError, ValueError, KeyError, AttributeError):
            return  # the core's validation names it
    import warnings

    from encoder_ctrl.config import _caller_stacklevel

    warnings.warn(
        "sweep: seeds have no effect here: the seed draws the encoder's edge errors and a "
        "differentiator's output noise, and every run has encoder.edge_tolerance = 0 (ideal "
        "edges) and no estimator.noise, so every seed gives the same row; set "
        "encoder.edge_tolerance (in base or the grid) or drop seeds",
        SeedsWithoutEffectWarning,
        stacklevel=_caller_stacklevel(),
    )


def _too_long(d: Mapping[str, Any]) -> bool:
    """Whether a run would take more steps than a run may (a cheap check:
    numbers only; the core's validation names anything else)."""
    try:
        return float(d["duration"]) > MAX_RUN_STEPS * float(d["period"])
    except (TypeError, ValueError, KeyError):
        return False


def _check_lengths(dicts: list[dict[str, Any]]) -> None:
    """Every run's length within the limit of a run, refused naming the run."""
    for index, d in enumerate(dicts):
        try:
            check_run_length(d)
        except _core.ConfigError as e:
            e.run = index
            raise


def _at_run(err: _core.ConfigError, rows: list[dict[str, Any]]) -> _core.ConfigError:
    """The core's error of run ``err.run`` as ``sweep: run i (field=value, ...): ...``
    (the same class and attributes); the top-level ``period`` named as set."""
    err = _user_path(err)  # type: ignore[assignment]
    out = copy.copy(err)
    if err.run is None:
        out.args = (f"sweep: {err}",)
        return out
    varied = ", ".join(f"{k}={v!r}" for k, v in rows[err.run].items())
    detail = err.reason if err.path is None else f"{err.path}: {err.reason}"
    out.args = (f"sweep: run {err.run} ({varied}): {detail}",)
    return out


# ---------------------------------------------------------------- heat map


def heat_map(
    frame: pd.DataFrame,
    rows: str,
    columns: str,
    metric: str,
    *,
    log: bool = False,
    annotate: bool = True,
    ax: Any = None,
    fmt: str = ".3g",
) -> Any:
    """A heat map of ``metric`` from :func:`sweep` results over two varied
    fields, averaged over seeds (and anything else varied), each cell
    annotated with its value.

    Parameters
    ----------
    frame
        The results (one row per run).
    rows, columns
        The varied fields along the y and the x axis (dotted names, as in
        the frame's columns).
    metric
        The column to draw (``rms_error_counts``, ...).
    log
        A logarithmic colour scale (every cell must then be > 0; a cell of a
        failed run, NaN, stays blank).
    annotate
        Write each cell's value in it (``fmt``); blank cells say ``n/a``.
    ax
        A matplotlib Axes to draw on; default a new figure (no pyplot).

    Returns
    -------
    matplotlib.axes.Axes
        The axes (the figure is ``ax.figure``); its first image holds the
        table, rows in the order the fields first appear.
    """
    for name in (rows, columns, metric):
        if not isinstance(name, str) or name not in frame.columns:
            raise KeyError(
                f"heat_map: {name!r} is not a column of the results; columns: "
                f"{', '.join(map(str, frame.columns))}"
            )
    keys = frame[[rows, columns]].apply(
        lambda col: col.map(lambda v: repr(v) if isinstance(v, (list, dict)) else v)
    )
    mean = keys.assign(**{metric: frame[metric]}).groupby([rows, columns], sort=False)[metric]
    table = mean.mean().unstack(columns)
    values = table.to_numpy(dtype=np.float64)
    finite = values[np.isfinite(values)]
    norm = None
    if log:
        if finite.size and np.any(finite <= 0):
            raise ValueError(
                f"heat_map: a logarithmic scale needs every {metric} > 0, got "
                f"{float(np.min(finite)):g}; draw it with log=False"
            )
        if finite.size:
            from matplotlib.colors import LogNorm

            norm = LogNorm(vmin=float(np.min(finite)), vmax=float(np.max(finite)))
    if ax is None:
        from encoder_ctrl._plotting import subplots

        _, ax = subplots(figsize=(6.5, 4.8), layout="constrained")
    image = ax.imshow(
        np.ma.masked_invalid(values), origin="lower", aspect="auto", cmap="viridis", norm=norm
    )
    ax.set_xticks(range(table.shape[1]), [_cell_label(v) for v in table.columns])
    ax.set_yticks(range(table.shape[0]), [_cell_label(v) for v in table.index])
    ax.set_xlabel(columns)
    ax.set_ylabel(rows)
    ax.figure.colorbar(image, ax=ax, label=metric + (" (log scale)" if log else ""))
    if annotate:
        shade = image.norm(np.where(np.isfinite(values), values, np.nan))
        for i in range(values.shape[0]):
            for k in range(values.shape[1]):
                v = values[i, k]
                text = format(v, fmt) if np.isfinite(v) else "n/a"
                dark = bool(np.isfinite(v) and float(shade[i, k]) < 0.5)
                ax.text(k, i, text, ha="center", va="center", fontsize=7,
                        color="white" if dark else "black")  # fmt: skip
    ax.set_title(f"{metric} over {rows} x {columns}", fontsize=9)
    return ax


def _cell_label(value: Any) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)
