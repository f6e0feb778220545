"""Peer comparison with LAMMPS (legacy gran/hertz/history + nve/sphere) on the same dense
periodic box: with convention="lammps" granrust runs the same physics, so the two
trajectories agree to round-off over a short run. Skipped when LAMMPS is not installed
(`pip install 'lammps[mpi]'`, with LD_LIBRARY_PATH=<venv>/lib as scripts/test.sh sets)."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benches"))
lammps_box = pytest.importorskip("lammps_box")


def _lammps_available() -> bool:
    try:
        from lammps import lammps

        lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"]).close()
        return True
    except Exception:  # the module, or its MPI library, is missing
        return False


pytestmark = pytest.mark.skipif(not _lammps_available(), reason="LAMMPS (pip install 'lammps[mpi]') not available")


@pytest.mark.parametrize("convention, same", [("lammps", True), ("granrust", False)])
def test_same_box_same_trajectory_as_lammps(convention: str, same: bool) -> None:
    packing = lammps_box.fcc_box(4, lammps_box.RADIUS, 0.6)
    vel = lammps_box.gaussian_velocities(len(packing.positions), 0.5, seed=3)
    lammps_box.CONVENTION = convention
    try:
        g = lammps_box.granrust_run(packing.positions, vel, packing.box, 200, 1)
    finally:
        lammps_box.CONVENTION = "lammps"
    peer = lammps_box.lammps_run(packing.positions, vel, packing.box, 200)
    rel = abs(g.kinetic_energy / peer.kinetic_energy - 1)
    print(f"\n{convention}: |KE_g/KE_l - 1| = {rel:.2e}, Z_g = {g.mean_contacts:.4f}, Z_l = {peer.mean_contacts:.4f}")
    if same:
        assert rel < 1e-10
        assert g.mean_contacts == peer.mean_contacts
    else:
        # granrust's own rules (arm R - delta/2, implicit damping) differ from LAMMPS' by
        # O(delta/R) per contact: measurably, yet close.
        assert 1e-10 < rel < 5e-2
    assert np.isfinite(g.kinetic_energy)
