"""The paper's table values for the spacetime regimes, beside which every scan and report prints ours."""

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
