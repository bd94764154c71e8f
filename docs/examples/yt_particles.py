#!/usr/bin/env python3
"""Load the particles of a piernik-mpi output into yt.

yt's GDF reader opens the grid fields of an output (yt.load(file)) but not the
/particles group. This script reads /particles with h5py and hands it to
yt.load_particles, with the domain, periodicity and time of the file.

Usage: python3 docs/examples/yt_particles.py out/dust_in_gas/dust_in_gas_0010.h5

It prints the particle count and total mass as yt sees them and checks that they
equal what h5py reads from the file (exit 1 if not).
"""
import sys

import h5py
import numpy as np
import yt


def load_particles(path):
    """The particles of the output `path` as a yt dataset (None if there are none left),
    and the h5py arrays."""
    with h5py.File(path, "r") as f:
        if "particles" not in f:
            sys.exit(f"{path}: no /particles group (the scene has no particles)")
        arrays = {name: d[()] for name, d in f["particles"].items()}
        sp = f["simulation_parameters"].attrs
        bbox = np.array([sp["domain_left_edge"], sp["domain_right_edge"]], dtype=float).T
        # Six ints: x low, x high, y low, y high, z low, z high; 0 = periodic.
        bc = np.asarray(sp["boundary_conditions"])
        time = float(sp["current_time"])
    if arrays["x"].size == 0:
        return None, arrays  # yt.load_particles cannot index an empty set
    data = {
        ("io", "particle_position_x"): arrays["x"],
        ("io", "particle_position_y"): arrays["y"],
        ("io", "particle_position_z"): arrays["z"],
        ("io", "particle_velocity_x"): arrays["vx"],
        ("io", "particle_velocity_y"): arrays["vy"],
        ("io", "particle_velocity_z"): arrays["vz"],
        ("io", "particle_mass"): arrays["mass"],
        ("io", "particle_index"): arrays["id"].astype(np.int64),
        ("io", "particle_monomers"): arrays["monomers"].astype(np.float64),
    }
    if "gyration_radius" in arrays:
        data[("io", "particle_gyration_radius")] = arrays["gyration_radius"]
    # Code units: length, mass and time 1 (yt's default unit system is cgs, so these read
    # as cm, g and s).
    ds = yt.load_particles(
        data,
        length_unit=1.0,
        mass_unit=1.0,
        time_unit=1.0,
        bbox=bbox,
        sim_time=time,
        periodicity=tuple(bool(bc[2 * d] == 0) for d in range(3)),
    )
    return ds, arrays


def main():
    if len(sys.argv) != 2:
        sys.exit(f"usage: {sys.argv[0]} OUTPUT.h5")
    ds, arrays = load_particles(sys.argv[1])
    if ds is None:
        print("particles: 0")
        return
    ad = ds.all_data()
    count = int(ad["io", "particle_mass"].size)
    mass = float(ad["io", "particle_mass"].sum().in_units("code_mass"))
    print(f"particles: {count}")
    print(f"total mass: {mass:.17g}")
    want = arrays["mass"].sum()
    # yt may sum in another order than numpy: equal to round-off.
    if count != arrays["mass"].size or not np.isclose(mass, want, rtol=1e-12, atol=0.0):
        sys.exit(f"yt sees {count} particles of mass {mass}, the file has {arrays['mass'].size} of mass {want}")


if __name__ == "__main__":
    main()
