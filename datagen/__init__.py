"""Dataset factory: VPT-style HDF5 datasets from simulated grasp trials."""
