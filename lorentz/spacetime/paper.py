"""The paper's table values for the spacetime regimes, beside which every scan and report prints ours."""

from __future__ import annotations

from dataclasses import dataclass

# Paper, Table 2: (w, r_tr) -> (G_tt(0), separation, r_h or None, black hole?)
PAPER_DECAY = {
    (0.08, 0.35): (0.291, 460, 0.470, True), (0.08, 0.20): (-2.275, 159, None, False),
    (0.08, 0.10): (-14046, 49, None, False), (0.04, 0.35): (-0.001, 573, None, False),
    (0.04, 0.20): (0.013, 285, 0.019, True), (0.04, 0.10): (-70621, 60, None, False),
    (0.02, 0.35): (0.243, 560, 0.172, True), (0.02, 0.20): (0.094, 352, 0.207, True),
    (0.02, 0.10): (-151163, 89, None, False), (0.01, 0.35): (0.189, 569, 0.184, True),
    (0.01, 0.20): (1.402, 377, 0.203, True), (0.01, 0.10): (-154778, 130, None, False),
}
# Paper, Table 3: L_c -> (G_tt(0), r_h or None, separation)
PAPER_LC = {3.0: (-282, None, 21), 4.0: (-124, None, 50), 5.0: (-2337, None, 96), 6.0: (-59685, None, 219),
            7.0: (0.017, 0.204, 281), 8.0: (72.3, 0.211, 623)}


@dataclass(frozen=True)
class PaperTable:
    """One of the paper's scan tables: the regime it ran, the clamp values all its rows share, the
    clamp keys that index its rows, the rows, and the names of a row's values (``columns``)."""

    name: str
    regime: str
    fixed: dict
    keys: tuple[str, ...]
    rows: dict
    columns: tuple[str, ...] = ()

    def values(self, key: str) -> list:
        """The values clamp key ``key`` takes over the rows, in the rows' order, each once."""
        i = self.keys.index(key)
        out: list = []
        for row in self.rows:
            v = row[i] if len(self.keys) > 1 else row
            if v not in out:
                out.append(v)
        return out

    def row(self, regime: str, clamp: dict):
        """The paper's values for a run of ``regime`` with ``clamp`` (a dict), or None."""
        if regime != self.regime or any(clamp.get(k) != v for k, v in self.fixed.items()):
            return None
        key = tuple(clamp.get(k) for k in self.keys)
        return self.rows.get(key if len(key) > 1 else key[0])


TABLES = (PaperTable("decay", "btz3d", {"L_c": 6.0, "L_f": 0.5}, ("w", "r_tr"), PAPER_DECAY,
                     ("G_tt(0)", "separation", "r_h", "black hole")),
          PaperTable("lc", "schwarzschild4d", {"w": 0.01, "r_tr": 0.2, "L_f": 0.5}, ("L_c",), PAPER_LC,
                     ("G_tt(0)", "r_h", "separation")))


def paper_row(regime: str, clamp: dict) -> tuple[str | None, tuple | None]:
    """(table name, the paper's values) of the first table that holds a run of ``regime`` with ``clamp``."""
    for table in TABLES:
        values = table.row(regime, clamp)
        if values is not None:
            return table.name, values
    return None, None
