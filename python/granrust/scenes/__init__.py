"""Scene builders: the thesis set-ups and the packings they start from."""
from granrust.scenes.packing import LatticePacking, fcc_box, gaussian_velocities

__all__ = ["LatticePacking", "fcc_box", "gaussian_velocities"]
