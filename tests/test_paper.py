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
