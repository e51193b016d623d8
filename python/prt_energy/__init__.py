"""prt_energy: traction power and energy of PRT vehicles on candidate routes.

The physics is the Rust core (prt-core); this package is its Python face.

>>> import prt_energy as pe
>>> route = pe.Route.from_elements([
...     {"type": "line", "length_m": 20},
...     {"type": "arc", "length_m": 23.56, "radius_m": 15, "direction": "left"},
...     {"type": "line", "length_m": 20},
... ], id="r1")
>>> result = pe.evaluate(route)
>>> round(result.summary["time_s"], 1) > 0
True

Everything is SI and named with its unit: ``speed_mps``, ``energy_net_j``,
``power_traction_w``. Errors are :class:`InputError` (and its
:class:`NetworkError`) and :class:`OutsideLossMapError`, all
:class:`PrtEnergyError`, a ``ValueError``; each carries ``kind``,
``route_id``, ``field``, ``value`` and ``s_m`` (None where they do not apply).

For pipelines: ``evaluate_many(..., as_frame=True)`` gives a pandas
DataFrame (columns in :mod:`prt_energy.frame`; ``pip install
prt-energy[pandas]``); Route, Vehicle, Limits and LossMap pickle, for
multiprocessing and joblib; :mod:`prt_energy.dask` evaluates shards or a
bag of routes on a Dask cluster (``pip install prt-energy[dask]``).
"""

from ._prt import (
    Fleet,
    InputError,
    Limits,
    LossMap,
    NetworkError,
    OutsideLossMapError,
    PrtEnergyError,
    Result,
    Route,
    Vehicle,
    __version__,
    evaluate,
    evaluate_file,
    evaluate_many,
    power_breakdown,
    size,
    size_file,
    synth_routes,
)
from .plot import plot_loss_map

__all__ = [
    "Fleet",
    "InputError",
    "Limits",
    "LossMap",
    "NetworkError",
    "OutsideLossMapError",
    "PrtEnergyError",
    "Result",
    "Route",
    "Vehicle",
    "__version__",
    "evaluate",
    "evaluate_file",
    "evaluate_many",
    "plot_loss_map",
    "power_breakdown",
    "size",
    "size_file",
    "synth_routes",
]
