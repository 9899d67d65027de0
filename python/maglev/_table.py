"""Sweep grids from Python values, and the sweep table as a pandas DataFrame."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Dict, List, Sequence, Tuple

import numpy as np
import pandas as pd

from . import _native


def _values(key: str, values: Any) -> List[Any]:
    if isinstance(values, np.ndarray):
        values = values.tolist()
    if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
        raise TypeError(
            f"vary[{key!r}]: expected a list of values or a SPEC string such as '15:35:1', got {values!r}"
        )
    out = list(values)
    if not out:
        raise ValueError(f"vary[{key!r}]: no values")
    return out


def vary_specs(vary: Mapping[Any, Any]) -> List[str]:
    """``--vary KEY=SPEC`` arguments of a ``vary`` mapping.

    Each key is a scenario key (any key ``with_set`` takes) and its value a list of values
    (numbers, strings, lists: one run each) or a SPEC string exactly as ``--vary`` takes it
    (``"15:35:1"``, ``"0.025,0.05"``). Keys that move together are one tuple key with a
    tuple of lists of one length: ``{("motion.speed", "run.duration"): ([10, 20], [10, 5.5])}``.
    The grid is the product of the entries, the first varying slowest (as ``maglev sweep``).
    """
    if not isinstance(vary, Mapping) or not vary:
        raise TypeError("vary: expected a non-empty dict {key: [values]}")
    specs = []
    for key, values in vary.items():
        if isinstance(key, tuple):
            if not isinstance(values, (tuple, list)) or len(values) != len(key):
                raise TypeError(
                    f"vary[{key!r}]: keys that move together take one list of values per key ({len(key)} lists)"
                )
            specs.append("; ".join(_spec(k, v) for k, v in zip(key, values)))
        else:
            specs.append(_spec(key, values))
    return specs


def _spec(key: Any, values: Any) -> str:
    if not isinstance(key, str):
        raise TypeError(f"vary: keys are scenario keys such as 'motion.speed', got {key!r}")
    if isinstance(values, str):
        return f"{key}={values}"
    return f"{key}=" + ",".join(_native.toml_literal(key, v) for v in _values(key, values))


def frame(columns: Sequence[Tuple[str, str, List[Any]]]) -> pd.DataFrame:
    """The DataFrame of a sweep table's typed columns (as ``sweep.parquet`` types them)."""
    data: Dict[str, Any] = {}
    for name, kind, values in columns:
        missing = any(v is None for v in values)
        if kind == "int":
            data[name] = pd.array(values, dtype="Int64") if missing else np.array(values, dtype=np.int64)
        elif kind == "double":
            data[name] = np.array([np.nan if v is None else v for v in values], dtype=np.float64)
        elif kind == "bool":
            data[name] = pd.array(values, dtype="boolean") if missing else np.array(values, dtype=bool)
        else:
            data[name] = pd.Series(values, dtype=object) if all(v is None for v in values) else pd.Series(values)
    df = pd.DataFrame(data)
    df.index.name = None
    return df
