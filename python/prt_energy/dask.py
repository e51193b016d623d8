"""Batches past one machine: routes evaluated as the partitions of a Dask
DataFrame, on whatever cluster the current Dask client has (or Dask's
local scheduler without one).

Dask is an optional extra: ``pip install prt-energy[dask]`` (from a
checkout, ``pip install .[dask]``) brings ``dask[distributed]`` and pandas.

>>> import prt_energy.dask as ped                               # doctest: +SKIP
>>> frame = ped.evaluate(["shard-0.jsonl", "shard-1.jsonl"], config="study.json")
>>> frame.groupby("mode").energy_net_j.sum().compute()

Each partition is evaluated on a worker by the same compiled core as
:func:`prt_energy.evaluate_file` or :func:`prt_energy.evaluate_many`, so its
rows are the ``as_frame=True`` rows of those calls (columns and dtypes in
:mod:`prt_energy.frame`). The meta is given, so Dask never runs a partition
to learn it. This module schedules nothing itself; see docs/distributed.md
for a real cluster, and for threads: each task runs on ``threads`` rayon
threads (default: every core of its worker's machine), beside the worker's
own Dask threads.
"""

from __future__ import annotations

import os
from typing import Any, Optional, Sequence, Union

from . import evaluate_file, evaluate_many
from .frame import empty_frame

_Path = Union[str, "os.PathLike[str]"]


def _dask() -> Any:
    try:
        import dask
        import dask.bag
        import dask.dataframe
    except ImportError as e:
        raise ImportError(
            "prt_energy.dask needs Dask: pip install 'prt-energy[dask]' "
            "(from a checkout: pip install '.[dask]'), or pip install 'dask[distributed]' pandas"
        ) from e
    return dask


def _evaluate_shard(path: str, config: Optional[str], step_m: Any, headwind_mps: Any, driving: Any, threads: Any) -> Any:
    """One partition: a file of routes (a JSON Lines shard), on a worker."""
    return evaluate_file(
        path,
        config=config,
        step_m=step_m,
        headwind_mps=headwind_mps,
        driving=driving,
        threads=threads,
        as_frame=True,
    )


def _evaluate_routes(routes: Sequence[Any], settings: dict) -> Any:
    """One partition: the Route objects of a bag partition, on a worker."""
    return evaluate_many(list(routes), as_frame=True, **settings)


def evaluate(
    paths_or_bag: Union[_Path, Sequence[_Path], Any],
    *,
    config: Optional[_Path] = None,
    vehicle: Any = None,
    loss_map: Any = None,
    limits: Any = None,
    headwind_mps: Optional[float] = None,
    step_m: Optional[float] = None,
    driving: Any = None,
    threads: Optional[int] = None,
) -> Any:
    """A dask DataFrame of the routes' summaries, one partition a shard or
    a bag partition, in their order.

    ``paths_or_bag`` is either

    - a path, or a sequence of paths, of route files in the CLI's input
      format (JSON Lines shards, ``.jsonl``, or JSON files): each is a
      partition, evaluated with :func:`prt_energy.evaluate_file`. Settings
      come from ``config`` (a JSON file of settings and no routes, as
      ``prt-energy eval --config``); ``step_m``, ``headwind_mps`` and
      ``driving`` override it as they override the CLI's. The workers
      open the paths themselves, so on a cluster they must be readable
      there (a shared file system, or the same files on every machine);
    - a ``dask.bag.Bag`` of :class:`prt_energy.Route`: each bag partition
      is evaluated with :func:`prt_energy.evaluate_many`, with ``vehicle``,
      ``loss_map``, ``limits``, ``headwind_mps``, ``step_m`` and ``driving``
      (pickled to the workers with the routes).

    ``threads`` is each task's rayon threads (default: every core of the
    worker's machine). A failed route keeps its row with its error, as in
    :func:`prt_energy.evaluate_many`; an unreadable shard fails its task,
    and so the compute, with the file's error.
    """
    dask = _dask()
    meta = empty_frame()
    if isinstance(paths_or_bag, dask.bag.Bag):
        if config is not None:
            raise ValueError(
                "config= applies to shards (paths); give a bag's settings as vehicle=, loss_map=, "
                "limits=, headwind_mps=, step_m= and driving="
            )
        settings: dict = {"vehicle": vehicle, "loss_map": loss_map, "limits": limits, "driving": driving, "threads": threads}
        if headwind_mps is not None:
            settings["headwind_mps"] = headwind_mps
        if step_m is not None:
            settings["step_m"] = step_m
        # the settings go to the workers once, as one object every task shares
        shared = dask.delayed(settings, pure=True)
        parts = [dask.delayed(_evaluate_routes, pure=True)(p, shared) for p in paths_or_bag.to_delayed()]
        return dask.dataframe.from_delayed(parts, meta=meta, verify_meta=False)

    given = [name for name, value in (("vehicle", vehicle), ("loss_map", loss_map), ("limits", limits)) if value is not None]
    if given:
        raise ValueError(
            f"{', '.join(n + '=' for n in given)} apply to a bag of routes; shards (paths) take "
            "their vehicle, loss map and limits from config= (a JSON file of settings)"
        )
    if isinstance(paths_or_bag, (str, os.PathLike)):
        paths = [paths_or_bag]
    else:
        paths = list(paths_or_bag)
    if not paths:
        raise ValueError("paths_or_bag: no shards given")
    paths = [os.fspath(p) for p in paths]
    cfg = os.fspath(config) if config is not None else None
    # from_map would turn the text columns into Dask's own string dtype
    # (from_delayed does not): built without it, a shard's partition has the
    # dtypes of evaluate_file(as_frame=True), as a bag's has evaluate_many's
    with dask.config.set({"dataframe.convert-string": False}):
        return dask.dataframe.from_map(
            _evaluate_shard,
            paths,
            args=(cfg, step_m, headwind_mps, driving, threads),
            meta=meta,
            enforce_metadata=False,
            label="prt-energy-evaluate",
        )
