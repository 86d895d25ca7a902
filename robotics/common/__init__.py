"""What the robot regimes share: A* search, the lattice, geodesic refinement, the suite runner, its tables, files and page."""
