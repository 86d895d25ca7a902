"""The paper's scan tables are found by a run's regime and clamp, not by its name."""

from lorentz.spacetime.paper import PAPER_DECAY, PAPER_LC, paper_row


def test_a_decay_run_finds_its_table_2_row():
    clamp = {"kind": "radial", "L_c": 6.0, "L_f": 0.5, "w": 0.02, "r_tr": 0.2}
    assert paper_row("btz3d", clamp) == ("decay", PAPER_DECAY[(0.02, 0.2)])


def test_an_lc_run_finds_its_table_3_row():
    clamp = {"kind": "radial", "L_c": 8.0, "L_f": 0.5, "w": 0.01, "r_tr": 0.2}
    assert paper_row("schwarzschild4d", clamp) == ("lc", PAPER_LC[8.0])


def test_runs_outside_the_tables_have_no_paper_row():
    assert paper_row("btz3d", {"L_c": 5.0, "L_f": 0.5, "w": 0.02, "r_tr": 0.2}) == (None, None)  # not Table 2's L_c
    assert paper_row("schwarzschild4d", {"L_c": 6.0, "L_f": 0.5, "w": 0.02, "r_tr": 0.2}) == (None, None)  # w
    assert paper_row("planar2d", {"kind": "uniform", "L": 12.0}) == (None, None)


def _line(seed: int, verdict: str, horizons: list[float], sep: float) -> dict:
    return {"seed": seed, "status": "done", "metrics": {"separation": sep},
            "evaluation": {"validator": {"horizons": horizons, "per_slice": [{"verdict": verdict, "g_tt_center": -1.0}]},
                           "metrics": {"validator.g_tt_center": -0.9, "validator.sep_fresh": sep},
                           "verdicts": {"verdict": verdict, "genuine_horizon": False,
                                        "black_hole_horizon": bool(horizons)}}}


def test_the_spacetime_table_reads_the_outermost_horizon_and_counts_verdicts():
    from lorentz.spacetime.reproduction import COLUMNS, spacetime_table

    cell = {"label": "static", "regime": "btz3d", "point": {"w": 0.01, "r_tr": 0.35}, "planned": [0, 1, 2],
            "config": {"field": {"clamp": {"L_c": 6.0, "L_f": 0.5, "r_tr": 0.35, "w": 0.01, "kind": "radial"}}},
            "lines": [_line(0, "rotating_black_hole", [0.201, 0.234, 0.368], 6.0),
                      _line(1, "rotating_black_hole", [0.369, 0.23], 6.2), _line(2, "g_tt_flip", [], 1.4)]}
    (table,) = spacetime_table([cell])
    (row,) = table["rows"]
    col = {c: i for i, c in enumerate(table["columns"])}
    assert table["columns"][:len(COLUMNS)] == list(COLUMNS)
    assert (row["done"], row["planned"]) == (3, 3)
    assert row["cells"][col["outer horizon r"]] == {"values": [0.368, 0.369]}  # the outermost, not the first
    assert row["cells"][col["verdicts"]] == {"counts": {"rotating_black_hole": 2, "g_tt_flip": 1}, "n": 3,
                                             "flags": {"genuine": 0, "black_hole_horizon": 2}}
    assert row["cells"][col["sep (training, held-out)"]] == {"values": [6.0, 6.2, 1.4]}
    assert row["cells"][col["paper: separation"]] == {"value": 569.0}  # Table 2's (0.01, 0.35) row
