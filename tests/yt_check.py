#!/usr/bin/env python3
"""Checks piernik-mpi GDF outputs the way users read them: through yt, against h5py.

    python3 tests/yt_check.py [--xdmf INDEX.xdmf] [--initial sod|dust_fronts] FILE.h5 [FILE.h5 ...]

For every FILE: `yt.load` opens it; domain edges, dimensions, dimensionality and current
time agree with /simulation_parameters; every field of /data/grid_0000000000 is read through
yt (the grid, and a covering grid of the whole domain) and equals, bit for bit, what h5py
reads from the file transposed to yt's (x, y, z) indexing (the file is (nz, ny, nx)); the
GDF groups, attributes and index datasets of SPEC.md are present with the right types.

--initial NAME: the first FILE is the initial state of that shipped problem with its default
parameters; its fields, located by yt's own cell coordinates, are compared with the analytic
initial condition (this catches a layout error that yt and h5py would share).

--xdmf INDEX: the XDMF index parses as XML and lists every FILE (in order, once each), with
its current_time, its fields and the right dataset dimensions (the particles in the index
are checked by tests/xdmf_check.py).

Exit status 0 when all checks pass, 1 on any mismatch (each printed), 3 when yt or h5py is
missing.
"""

import argparse
import os
import sys
import xml.etree.ElementTree as ET

try:
    import h5py
    import numpy as np
    import yt
except ImportError as e:  # pragma: no cover
    print(f"yt_check: cannot import {e.name}: yt, h5py and numpy are needed; run ci/setup", file=sys.stderr)
    sys.exit(3)

yt.set_log_level(40)

FAILURES = []


def fail(msg):
    FAILURES.append(msg)
    print(f"MISMATCH: {msg}", file=sys.stderr)


def check(cond, msg):
    if not cond:
        fail(msg)
    return cond


def attr_str(v):
    return v.decode() if isinstance(v, (bytes, np.bytes_)) else str(v)


def check_layout(path, f):
    """The GDF groups, attributes and datasets that SPEC.md lists."""
    for g in ["gridded_data_format", "simulation_parameters", "field_types", "data/grid_0000000000"]:
        check(g in f, f"{path}: group /{g} missing")
    gdf = f["gridded_data_format"].attrs
    check(attr_str(gdf.get("data_software", b"")) == "piernik-mpi", f"{path}: data_software is not piernik-mpi")
    check("data_software_version" in gdf, f"{path}: data_software_version missing")
    check("format_version" in gdf, f"{path}: format_version missing")
    sp = f["simulation_parameters"].attrs
    want = {
        "current_time": None,
        "domain_left_edge": None,
        "domain_right_edge": None,
        "domain_dimensions": None,
        "dimensionality": None,
        "boundary_conditions": None,
        "num_ghost_zones": 0,
        "field_ordering": 1,
        "refine_by": 2,
        "geometry": 0,
        "cosmological_simulation": 0,
        "unique_identifier": None,
    }
    for k, v in want.items():
        if check(k in sp, f"{path}: simulation_parameters.{k} missing") and v is not None:
            check(int(np.asarray(sp[k]).reshape(-1)[0]) == v, f"{path}: simulation_parameters.{k} = {sp[k]}, want {v}")
    check(np.asarray(sp["boundary_conditions"]).size == 6, f"{path}: boundary_conditions must have 6 entries")
    for k in ["domain_left_edge", "domain_right_edge"]:
        check(np.asarray(sp[k]).dtype == np.float64 and np.asarray(sp[k]).shape == (3,), f"{path}: {k} must be 3 f64")
    for k in ["domain_dimensions", "boundary_conditions"]:
        check(np.asarray(sp[k]).dtype.kind == "i", f"{path}: {k} must be integers")
    for k in ["step", "nranks", "problem"]:
        check(k in f.attrs, f"{path}: root attribute {k} missing")
    for k in ["grid_parent_id", "grid_level", "grid_left_index", "grid_dimensions", "grid_particle_count"]:
        check(k in f, f"{path}: dataset /{k} missing")
    dims = np.asarray(sp["domain_dimensions"])
    check(list(np.asarray(f["grid_dimensions"]).reshape(-1)) == list(dims), f"{path}: grid_dimensions != domain_dimensions")
    grid = f["data/grid_0000000000"]
    for name in grid:
        check(name in f["field_types"], f"{path}: /field_types/{name} missing")
        if name in f["field_types"]:
            ft = f["field_types"][name].attrs
            for k in ["field_units", "field_name", "staggering"]:
                check(k in ft, f"{path}: /field_types/{name}.{k} missing")
            # Fixed-length strings: yt decodes field_units as bytes.
            check(
                isinstance(ft.get("field_units"), (bytes, np.bytes_)),
                f"{path}: /field_types/{name}.field_units is not a fixed-length string",
            )
        ds = grid[name]
        check(ds.dtype == np.float64, f"{path}: {name} is {ds.dtype}, want f64")
        check(ds.shape == (dims[2], dims[1], dims[0]), f"{path}: {name} has shape {ds.shape}, want (nz, ny, nx)")


def check_file(path):
    """yt against h5py for one output; returns (yt dataset, h5py file)."""
    f = h5py.File(path, "r")
    check_layout(path, f)
    sp = f["simulation_parameters"].attrs
    ds = yt.load(path)
    lo = np.asarray(sp["domain_left_edge"], dtype=float)
    hi = np.asarray(sp["domain_right_edge"], dtype=float)
    dims = np.asarray(sp["domain_dimensions"])
    check(np.array_equal(ds.domain_left_edge.to_value("code_length"), lo), f"{path}: yt domain_left_edge {ds.domain_left_edge} != {lo}")
    check(np.array_equal(ds.domain_right_edge.to_value("code_length"), hi), f"{path}: yt domain_right_edge {ds.domain_right_edge} != {hi}")
    check(np.array_equal(ds.domain_dimensions, dims), f"{path}: yt domain_dimensions {ds.domain_dimensions} != {dims}")
    check(ds.dimensionality == int(sp["dimensionality"]), f"{path}: yt dimensionality {ds.dimensionality} != {sp['dimensionality']}")
    t = float(sp["current_time"])
    check(float(ds.current_time.to_value("code_time")) == t, f"{path}: yt current_time {ds.current_time} != {t}")
    check(len(ds.index.grids) == 1, f"{path}: yt sees {len(ds.index.grids)} grids, want 1")
    g = ds.index.grids[0]
    check(np.array_equal(g.ActiveDimensions, dims), f"{path}: grid dimensions {g.ActiveDimensions} != {dims}")
    cg = ds.covering_grid(0, ds.domain_left_edge, ds.domain_dimensions)
    names = list(f["data/grid_0000000000"])
    check(len(names) > 0, f"{path}: no fields")
    yt_fields = {n for (t_, n) in ds.field_list if t_ == "gdf"}
    check(yt_fields == set(names), f"{path}: yt lists fields {sorted(yt_fields)}, the file has {sorted(names)}")
    for name in names:
        raw = f["data/grid_0000000000"][name][()]
        want = raw.transpose(2, 1, 0)  # (nz, ny, nx) -> yt's (x, y, z)
        check(np.all(np.isfinite(raw)), f"{path}: {name} has non-finite values")
        units = attr_str(f["field_types"][name].attrs["field_units"])
        for how, arr in [("grid", g["gdf", name]), ("covering grid", cg["gdf", name])]:
            if not check(arr.shape == want.shape, f"{path}: {name} through the yt {how} has shape {arr.shape}, want {want.shape}"):
                continue
            a = np.asarray(arr)
            if not np.array_equal(a, want):
                idx = np.unravel_index(np.argmax(np.abs(a - want)), a.shape)
                fail(f"{path}: {name} through the yt {how} differs from h5py at (x,y,z) = {idx}: {a[idx]} vs {want[idx]}")
            check(
                arr.units == yt.units.Unit(units, registry=ds.unit_registry),
                f"{path}: {name} has units {arr.units} in yt, the file says {units}",
            )
    return ds, f


def check_initial(name, ds, f):
    """The initial state of a shipped problem (default parameters), located by yt's coordinates."""
    g = ds.index.grids[0]
    x = g["index", "x"].to_value("code_length")
    y = g["index", "y"].to_value("code_length")
    lo = ds.domain_left_edge.to_value("code_length")
    hi = ds.domain_right_edge.to_value("code_length")
    if name == "sod":
        rho = g["gdf", "gas_density"].to_value()
        p = g["gdf", "gas_pressure"].to_value()
        left = x < 0.5 * (lo[0] + hi[0])
        check(np.all(rho[left] == 1.0) and np.all(rho[~left] == 0.125), "sod initial: gas_density is not 1 | 0.125 along x")
        check(np.allclose(p[left], 1.0, rtol=1e-14) and np.allclose(p[~left], 0.1, rtol=1e-14), "sod initial: gas_pressure is not 1 | 0.1 along x")
    elif name == "dust_fronts":
        fx = (x - lo[0]) / (hi[0] - lo[0])
        fy = (y - lo[1]) / (hi[1] - lo[1])
        iny = (fy > 0.3) & (fy < 0.7)
        left = (fx > 0.1) & (fx < 0.3) & iny
        right = (fx > 0.6) & (fx < 0.8) & iny
        rho = g["gdf", "dust_density"].to_value()
        vx = g["gdf", "dust_velocity_x"].to_value()
        vy = g["gdf", "dust_velocity_y"].to_value()
        check(left.any() and right.any(), "dust_fronts initial: no cell centre inside the fronts")
        check(np.all(rho[left | right] == 1.0), "dust_fronts initial: dust_density is not 1 inside the fronts (x, y as yt places them)")
        check(np.all(rho[~(left | right)] == 1e-6), "dust_fronts initial: dust_density is not 1e-6 outside the fronts")
        check(np.allclose(vx[left], 1.0) and np.allclose(vx[right], -0.5), "dust_fronts initial: dust_velocity_x is not +1 (left) / -0.5 (right)")
        check(np.all(vy == 0.0), "dust_fronts initial: dust_velocity_y is not 0")
    else:
        fail(f"--initial {name}: unknown problem")


def check_xdmf(index, files):
    try:
        root = ET.parse(index).getroot()
    except ET.ParseError as e:
        fail(f"{index}: not valid XML: {e}")
        return
    except OSError as e:
        fail(f"{index}: cannot read the XDMF index: {e}")
        return
    check(root.tag == "Xdmf", f"{index}: root element is {root.tag}, want Xdmf")
    series = root.findall("./Domain/Grid")
    if not check(len(series) == 1 and series[0].get("GridType") == "Collection", f"{index}: no temporal collection"):
        return
    grids = series[0].findall("Grid")
    names = [os.path.basename(p) for p in files]
    listed = [gr.get("Name") for gr in grids]
    check(listed == names, f"{index}: lists {listed}, the outputs are {names}")
    base = os.path.dirname(os.path.abspath(index))
    for gr, path in zip(grids, files):
        with h5py.File(path, "r") as f:
            t = float(f["simulation_parameters"].attrs["current_time"])
            dsets = f["data/grid_0000000000"]
            want = {n: dsets[n].shape for n in dsets}
        tv = gr.find("Time")
        check(tv is not None and float(tv.get("Value")) == t, f"{index}: time of {gr.get('Name')} is not {t}")
        # An output with particles is a spatial collection of the mesh and the particles
        # (tests/xdmf_check.py reads those through VTK).
        mesh = gr.find("Grid[@Name='mesh']") if gr.get("GridType") == "Collection" else gr
        if not check(mesh is not None, f"{index}: {gr.get('Name')} is a collection without a mesh"):
            continue
        attrs = {}
        for a in mesh.findall("Attribute"):
            item = a.find("DataItem")
            file_part, _, dset = item.text.strip().partition(":")
            check(os.path.exists(os.path.join(base, file_part)), f"{index}: {a.get('Name')} refers to missing file {file_part}")
            check(file_part == gr.get("Name"), f"{index}: {a.get('Name')} of {gr.get('Name')} points into {file_part}")
            check(dset == f"/data/grid_0000000000/{a.get('Name')}", f"{index}: {a.get('Name')} points at {dset}")
            attrs[a.get("Name")] = tuple(int(d) for d in item.get("Dimensions").split())
        check(set(attrs) == set(want), f"{index}: {gr.get('Name')} lists fields {sorted(attrs)}, the file has {sorted(want)}")
        for n, shp in attrs.items():
            check(want.get(n) == shp, f"{index}: {gr.get('Name')}/{n} has Dimensions {shp}, the dataset {want.get(n)}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("files", nargs="+")
    ap.add_argument("--xdmf")
    ap.add_argument("--initial")
    a = ap.parse_args()
    for i, path in enumerate(a.files):
        try:
            ds, f = check_file(path)
        except Exception as e:  # yt.load or a read failed
            fail(f"{path}: {type(e).__name__}: {e}")
            continue
        if i == 0 and a.initial:
            check_initial(a.initial, ds, f)
        print(f"{path}: t = {float(ds.current_time)}, dims {[int(d) for d in ds.domain_dimensions]}, {len(list(f['data/grid_0000000000']))} fields checked")
        f.close()
    if a.xdmf:
        check_xdmf(a.xdmf, a.files)
    if FAILURES:
        print(f"yt_check: {len(FAILURES)} mismatch(es)", file=sys.stderr)
        sys.exit(1)
    print("yt_check: all checks passed")


if __name__ == "__main__":
    main()
