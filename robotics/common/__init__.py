"""What the robot regimes share: A* search, the lattice, geodesic refinement, the suite runner and its page."""
