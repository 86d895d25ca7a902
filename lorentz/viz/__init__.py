"""Drawing and reporting, attached by the command line: progress bar, Rerun recording, colour maps, the run report."""
