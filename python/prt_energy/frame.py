"""A batch's summaries as a pandas DataFrame: ``evaluate_many(...,
as_frame=True)`` and ``evaluate_file(..., as_frame=True)``.

pandas is an optional extra: ``pip install prt-energy[pandas]`` (from a
checkout, ``pip install .[pandas]``). Without it ``as_frame=True`` raises an
ImportError that says so.

One row a route, in input order, with a default RangeIndex. The columns,
in this order, are the same for every call whatever the routes' driving
modes, so frames concatenate and Dask partitions agree (:func:`empty_frame`
has them all, with no rows):

- ``route_id`` (text);
- the summary in SI units, float64: ``length_m``, ``time_s``,
  ``mean_speed_mps``, ``max_speed_mps``, ``max_lateral_accel_mps2``,
  ``max_accel_mps2``, ``max_decel_mps2``, ``energy_net_j``,
  ``energy_motoring_j``, ``energy_braking_j``, ``energy_kinetic_j``,
  ``energy_aero_j``, ``energy_loss_j``, ``energy_grade_j``,
  ``peak_power_w``, ``mean_power_w``, ``peak_factor`` (NaN where the mean
  power is not positive, a downhill run), then ``sample_count`` (Int64);
- ``mode`` (text): ``minimum_time``, ``speed_trace``, ``drive_loop`` or
  ``comfort``;
- each mode's own figures, missing on the rows of other modes:
  ``samples_over_speed_limit`` (Int64; speed_trace), ``max_speed_error_mps``,
  ``max_overspeed_mps``, ``stop_error_m``, ``steps`` (Int64), ``reference``
  (text) (drive_loop), ``reference_time_s``, ``reference_energy_net_j``,
  ``time_ratio``, ``energy_ratio`` (drive_loop and comfort),
  ``max_jerk_mps3``, ``max_lateral_jerk_mps3`` (comfort);
- ``error`` (text): missing where the route ran, else the message the list
  of dicts and the CLI give.

A route that failed keeps its row: its ``route_id`` and ``error``, and
NaN (or ``<NA>`` for the Int64 counts, missing text) elsewhere.

Text columns have pandas' default string dtype: ``str`` in pandas 3
(missing is NaN), ``object`` before it (missing is None); test for a
missing value with ``isna()``. Counts are pandas' nullable ``Int64``, so a
failed row's count is ``<NA>`` rather than a float NaN.
"""

from __future__ import annotations

from typing import Any, Sequence, Tuple

#: The kinds of column the compiled core gives (see :func:`summary_frame`).
_KINDS = ("float", "count", "text")


def _pandas() -> Any:
    try:
        import pandas as pd  # type: ignore[import-untyped,unused-ignore]  # (no stubs needed)
    except ImportError as e:
        raise ImportError(
            "as_frame=True needs pandas: pip install 'prt-energy[pandas]' "
            "(from a checkout: pip install '.[pandas]'), or pip install pandas"
        ) from e
    return pd


def _text_dtype(pd: Any) -> Any:
    # pandas 3's default string dtype, else the object dtype pandas 2 gives text
    return "str" if int(pd.__version__.split(".")[0]) >= 3 else object


def summary_frame(columns: Sequence[Tuple[str, str, Any]]) -> Any:
    """The DataFrame of the columns the compiled core gives: ``(name, kind,
    values)`` with kind ``float`` (a float64 array), ``count`` (an int64
    array and its mask of missing values) or ``text`` (a list of str or
    None)."""
    pd = _pandas()
    text = _text_dtype(pd)
    data = {}
    for name, kind, values in columns:
        if kind == "float":
            data[name] = pd.Series(values, dtype="float64", copy=False)
        elif kind == "count":
            ints, missing = values
            data[name] = pd.Series(pd.arrays.IntegerArray(ints, missing), copy=False)
        elif kind == "text":
            data[name] = pd.Series(values, dtype=text)
        else:
            raise ValueError(f"column {name!r}: unknown kind {kind!r}, one of {', '.join(_KINDS)}")
    return pd.DataFrame(data)


def empty_frame() -> Any:
    """A frame of no rows with every column and dtype: what Dask is given as
    the meta of a partition, so it never runs one to learn it."""
    from . import evaluate_many

    return evaluate_many([], as_frame=True)
