"""``floes.Table``: columns of equal length, read by key or by attribute (``sim.bonds.normal_force``
or ``sim.bonds["normal_force"]``), the type of every table floes gives (``sim.bonds``,
``sim.failures``, ``sim.contacts``, ``Trajectory.bonds``, ``Trajectory.failures``,
``Trajectory.bonds_at(k)``)."""

from __future__ import annotations

import numpy as np


class Table(dict):
    """A table by column: a dict of equal-length NumPy arrays whose columns are also attributes.

    Examples:
        >>> t = Table(i=np.array([0, 1]), force=np.array([2.0, 3.0]))
        >>> len(t), t.force[1], t["i"][0], t.columns
        (2, 3.0, 0, ['i', 'force'])
    """

    def __len__(self):
        for col in self.values():
            return len(col)
        return 0

    @property
    def columns(self) -> list:
        """The column names, in order."""
        return list(self.keys())

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        try:
            return self[name]
        except KeyError:
            raise AttributeError(
                f"the table has no column {name!r}; its columns are {', '.join(self.keys())}"
            ) from None

    def __dir__(self):
        return sorted(set(super().__dir__()) | {k for k in self.keys() if k.isidentifier()})

    def to_pandas(self):
        """The table as a ``pandas.DataFrame`` (needs pandas: ``pip install pandas``)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError(
                "Table.to_pandas needs pandas, which is not installed: pip install pandas"
            ) from None
        return pd.DataFrame({k: np.asarray(v) for k, v in self.items()})

    def __repr__(self):
        return f"<floes table: {len(self)} rows; columns {', '.join(self.keys())}>"


__all__ = ["Table"]
