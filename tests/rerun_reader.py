"""Reading a Rerun recording back, for the tests: ``read_recording(path)``."""

from __future__ import annotations

from pathlib import Path
from typing import Any


def read_recording(path: str | Path, timeline: str = "epoch") -> dict[str, dict[str, list[tuple[int | None, Any]]]]:
    """What an .rrd file holds, via ``rerun.chunk.RrdReader``:
    {entity path: {component column (e.g. 'Scalars:scalars'): [(sequence, value), …]}} on the
    given sequence timeline, rows in its order; static rows have None.  Values are Python
    lists as Arrow gives them."""
    from rerun.chunk import RrdReader

    out: dict[str, dict[str, list]] = {}
    for chunk in RrdReader(str(path)).stream():
        batch = chunk.to_record_batch()
        names = [n for n in batch.schema.names if n not in {"rerun.controls.RowId", "log_time", *chunk.timeline_names}]
        epochs = batch.column(timeline).to_pylist() if timeline in batch.schema.names else [None] * batch.num_rows
        for name in names:
            col = batch.column(name).to_pylist()
            rows = out.setdefault(chunk.entity_path, {}).setdefault(name, [])
            rows.extend((e, v) for e, v in zip(epochs, col) if v is not None)
    for comps in out.values():
        for rows in comps.values():
            rows.sort(key=lambda ev: -1 if ev[0] is None else ev[0])
    return out
