//! Self-check of `piernik_mpi::output::h5par`: collective box writes with uneven box counts
//! (one rank with none when there are >= 3 ranks), 1-D concatenated datasets, GDF-style
//! attributes and small datasets; then the file is reopened and everything read back and
//! compared. Prints `h5par_demo OK` on rank 0.
//!
//! ```text
//! mpirun -n 3 target/release/examples/h5par_demo [FILE]            # default /tmp/h5par_demo.h5
//! mpirun -n 2 target/release/examples/h5par_demo --bench N [FILE]  # N^3 f64 write bandwidth
//! ```
//! Exit code 0 on success, 1 on any I/O error or mismatch.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use piernik_mpi::output::h5par::*;

type DynResult<T = ()> = std::result::Result<T, Box<dyn std::error::Error>>;

fn main() -> ExitCode {
    let Some(universe) = mpi::initialize() else {
        eprintln!("h5par_demo: MPI initialisation failed");
        return ExitCode::from(1);
    };
    let world = universe.world();
    let args: Vec<String> = std::env::args().skip(1).collect();
    // Everything HDF5 lives inside run(): all files are closed before `universe` drops.
    let res = if args.first().map(String::as_str) == Some("--bench") {
        let n = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(256);
        let path = args.get(2).cloned().unwrap_or_else(|| "/tmp/h5par_bench.h5".into());
        bench(&world, n, Path::new(&path))
    } else {
        let path = args.first().cloned().unwrap_or_else(|| "/tmp/h5par_demo.h5".into());
        run(&world, &PathBuf::from(path))
    };
    match res {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("h5par_demo: rank {}: {e}", world.rank());
            ExitCode::from(1)
        }
    }
}

/// Global shape (nz, ny, nx) of the test field and its boxes (uneven z/y cuts, 9 boxes).
const SHAPE: [usize; 3] = [7, 5, 6];
const ZCUTS: [usize; 4] = [0, 2, 3, 7];
const YCUTS: [usize; 4] = [0, 1, 4, 5];

fn all_boxes() -> Vec<([usize; 3], [usize; 3])> {
    let mut v = Vec::new();
    for z in 0..3 {
        for y in 0..3 {
            v.push((
                [ZCUTS[z], YCUTS[y], 0],
                [ZCUTS[z + 1] - ZCUTS[z], YCUTS[y + 1] - YCUTS[y], SHAPE[2]],
            ));
        }
    }
    v
}

/// Boxes owned by `rank`: round robin over the writer ranks; rank 1 has none when size >= 3.
fn my_boxes(rank: i32, size: i32) -> Vec<([usize; 3], [usize; 3])> {
    let writers: Vec<i32> = (0..size).filter(|&r| size < 3 || r != 1).collect();
    all_boxes()
        .into_iter()
        .enumerate()
        .filter(|(k, _)| writers[k % writers.len()] == rank)
        .map(|(_, b)| b)
        .collect()
}

fn linear(z: usize, y: usize, x: usize) -> f64 {
    ((z * SHAPE[1] + y) * SHAPE[2] + x) as f64
}

fn fill(offset: [usize; 3], dims: [usize; 3]) -> Vec<f64> {
    let mut v = Vec::with_capacity(dims.iter().product());
    for z in 0..dims[0] {
        for y in 0..dims[1] {
            for x in 0..dims[2] {
                v.push(linear(offset[0] + z, offset[1] + y, offset[2] + x));
            }
        }
    }
    v
}

/// Number of particles of `rank`: rank 1 has none.
fn n_local(rank: i32) -> usize {
    if rank == 1 {
        0
    } else {
        3 + 2 * rank as usize
    }
}

fn ensure(cond: bool, msg: impl FnOnce() -> String) -> DynResult {
    if cond {
        Ok(())
    } else {
        Err(msg().into())
    }
}

fn run(world: &SimpleCommunicator, path: &Path) -> DynResult {
    let (rank, size) = (world.rank(), world.size());
    let mine = my_boxes(rank, size);
    let total_n: usize = (0..size).map(n_local).sum();

    // ---------------- write ----------------
    let pf = ParFile::create(world, path)?;
    {
        let root = pf.file();
        attr_str(root, "problem", "h5par_demo")?;
        attr_u64(root, "nranks", size as u64)?;
        attr_u64(root, "step", 42)?;
        // A complete GDF 1.0 skeleton (one grid = the whole domain), so `yt.load` opens it.
        let gdf = root.create_group("gridded_data_format")?;
        attr_str(&gdf, "data_software", "piernik-mpi")?;
        attr_str(&gdf, "data_software_version", "0.1.0")?;
        attr_i64(&gdf, "format_version", 1)?;
        let sp = root.create_group("simulation_parameters")?;
        attr_f64(&sp, "current_time", 0.25)?;
        attr_f64_array(&sp, "domain_left_edge", &[0.0, 0.0, 0.0])?;
        attr_f64_array(&sp, "domain_right_edge", &[1.0, 1.0, 1.0])?;
        attr_i32_array(
            &sp,
            "domain_dimensions",
            &[SHAPE[2] as i32, SHAPE[1] as i32, SHAPE[0] as i32],
        )?;
        attr_i64(&sp, "dimensionality", 3)?;
        attr_i32_array(&sp, "boundary_conditions", &[0; 6])?;
        attr_i64(&sp, "num_ghost_zones", 0)?;
        attr_i64(&sp, "field_ordering", 1)?;
        attr_i64(&sp, "refine_by", 2)?;
        attr_i64(&sp, "geometry", 0)?;
        attr_i64(&sp, "cosmological_simulation", 0)?;
        attr_i64(&sp, "unique_identifier", 12345)?;
        attr_i64_array(&sp, "some_i64_array", &[-1, 2, 3])?;
        attr_f64_array(&sp, "empty_array", &[])?;
        let ft = root.create_group("field_types")?.create_group("gas_density")?;
        attr_str(&ft, "field_units", "g/cm**3")?;
        attr_str(&ft, "field_name", "gas_density")?;
        attr_str(&ft, "empty_string", "")?;
        attr_i64(&ft, "staggering", 0)?;
        attr_str(&ft, "field_units", "g/cm**3")?; // rewriting an attribute replaces it

        pf.write_small(root, "grid_parent_id", &[1], &[-1i64])?;
        pf.write_small(root, "grid_particle_count", &[1, 1], &[0i64])?;
        pf.write_small(root, "grid_left_index", &[1, 3], &[0i64, 0, 0])?;
        pf.write_small(
            root,
            "grid_dimensions",
            &[1, 3],
            &[SHAPE[2] as i64, SHAPE[1] as i64, SHAPE[0] as i64],
        )?;
        pf.write_small(root, "grid_level", &[1], &[0i64])?;
        pf.write_small(root, "scalar_small", &[], &[7.5f64])?;

        let grid = root.create_group("data")?.create_group("grid_0000000000")?;
        let data: Vec<Vec<f64>> = mine.iter().map(|&(o, d)| fill(o, d)).collect();
        let boxes: Vec<BoxData> = mine
            .iter()
            .zip(&data)
            .map(|(&(offset, dims), data)| BoxData { offset, dims, data })
            .collect();
        pf.write_boxes_f64(&grid, "gas_density", SHAPE, &boxes)?;
        ensure(pf.last_io_collective() == Some(true), || {
            format!("box write was not collective: {:?}", pf.last_io_collective())
        })?;
        // A dataset nobody writes a box into, and an invalid box (must fail on all ranks).
        pf.write_boxes_f64(&grid, "untouched", [2, 2, 2], &[])?;
        let bad = if rank == size - 1 {
            vec![BoxData {
                offset: [6, 0, 0],
                dims: [2, 1, 1],
                data: &[0.0, 0.0],
            }]
        } else {
            vec![]
        };
        let err = pf.write_boxes_f64(&grid, "bad", SHAPE, &bad);
        ensure(err.is_err(), || "an out-of-range box was accepted".into())?;

        // 1-D concatenations: ids = global index, x = id / 2.
        let parts = root.create_group("particles")?;
        let n = n_local(rank);
        let before: usize = (0..rank).map(n_local).sum();
        let ids: Vec<u64> = (0..n as u64).map(|i| before as u64 + i).collect();
        let off = pf.write_concat(&parts, "id", &ids)?;
        ensure(off == before as u64, || format!("offset {off} != {before}"))?;
        let xs: Vec<f64> = ids.iter().map(|&i| i as f64 * 0.5).collect();
        let off2 = pf.write_concat(&parts, "x", &xs)?;
        ensure(off2 == off, || "offsets of id and x differ".into())?;
        let off3 = pf.write_concat::<f64>(&parts, "empty", &[])?;
        ensure(off3 == 0, || "empty concat offset".into())?;
    }
    pf.close()?;

    // ---------------- read back ----------------
    let pf = ParFile::open(world, path)?;
    let root = pf.file();
    // Each rank reads the boxes another rank wrote (different counts per rank, some none).
    let other = my_boxes((rank + 1) % size, size);
    let mut bufs: Vec<Vec<f64>> = other.iter().map(|&(_, d)| vec![f64::NAN; d.iter().product()]).collect();
    {
        let mut rboxes: Vec<BoxDataMut> = other
            .iter()
            .zip(bufs.iter_mut())
            .map(|(&(offset, dims), data)| BoxDataMut { offset, dims, data })
            .collect();
        pf.read_boxes_f64("/data/grid_0000000000/gas_density", &mut rboxes)?;
    }
    for (&(o, d), b) in other.iter().zip(&bufs) {
        ensure(*b == fill(o, d), || format!("box at {o:?} read back wrong"))?;
    }
    // Rank 0 reads the whole field in one box, the others nothing.
    let mut whole = vec![0.0; SHAPE.iter().product()];
    {
        let mut rb = Vec::new();
        if rank == 0 {
            rb.push(BoxDataMut {
                offset: [0; 3],
                dims: SHAPE,
                data: &mut whole,
            });
        }
        pf.read_boxes_f64("/data/grid_0000000000/gas_density", &mut rb)?;
    }
    if rank == 0 {
        ensure(whole == fill([0; 3], SHAPE), || "whole field wrong".into())?;
    }
    // Error paths: wrong rank of dataset, box out of bounds (on one rank only).
    ensure(pf.read_boxes_f64("/particles/id", &mut []).is_err(), || {
        "1-D read as 3-D".into()
    })?;
    let mut tmp = [0.0; 2];
    let mut rb = Vec::new();
    if rank == 0 {
        rb.push(BoxDataMut {
            offset: [6, 0, 0],
            dims: [2, 1, 1],
            data: &mut tmp,
        });
    }
    ensure(
        pf.read_boxes_f64("/data/grid_0000000000/gas_density", &mut rb).is_err(),
        || "out-of-bounds read accepted".into(),
    )?;

    let n = n_local(rank);
    let before: usize = (0..rank).map(n_local).sum();
    let ids: Vec<u64> = pf.read_range("/particles/id", before as u64, n)?;
    ensure(ids == (before as u64..(before + n) as u64).collect::<Vec<_>>(), || {
        "ids wrong".into()
    })?;
    let all_x: Vec<f64> = pf.read_range("/particles/x", 0, if rank == 0 { total_n } else { 0 })?;
    if rank == 0 {
        ensure(
            all_x == (0..total_n).map(|i| i as f64 * 0.5).collect::<Vec<_>>(),
            || "x wrong".into(),
        )?;
    }
    ensure(root.dataset("particles/empty")?.shape() == vec![0], || {
        "empty shape".into()
    })?;
    let e: Vec<f64> = pf.read_range("/particles/empty", 0, 0)?;
    ensure(e.is_empty(), || "empty read".into())?;
    ensure(
        pf.read_range::<u64>("/particles/id", total_n as u64, 1).is_err(),
        || "range past end accepted".into(),
    )?;

    let gli: Vec<i64> = root.dataset("grid_left_index")?.read_raw()?;
    ensure(
        gli == vec![0, 0, 0] && root.dataset("grid_left_index")?.shape() == vec![1, 3],
        || "grid_left_index".into(),
    )?;
    let gd: Vec<i64> = root.dataset("grid_dimensions")?.read_raw()?;
    ensure(gd == vec![6, 5, 7], || format!("grid_dimensions {gd:?}"))?;
    ensure(root.dataset("scalar_small")?.read_scalar::<f64>()? == 7.5, || {
        "scalar_small".into()
    })?;
    ensure(root.attr("step")?.read_scalar::<u64>()? == 42, || "step attr".into())?;
    let t: f64 = root
        .group("simulation_parameters")?
        .attr("current_time")?
        .read_scalar()?;
    ensure(t == 0.25, || "current_time".into())?;
    let units = root.group("field_types/gas_density")?.attr("field_units")?;
    let dt = units.dtype()?;
    ensure(dt.is::<hdf5::types::FixedAscii<8>>() || dt.size() == 8, || {
        format!("field_units type size {} (expected fixed 8)", dt.size())
    })?;
    drop(units);
    pf.close()?;

    if rank == 0 {
        println!("h5par_demo OK ({size} ranks, {})", path.display());
    }
    Ok(())
}

/// Writes an n^3 f64 field split into z slabs over the ranks and prints the bandwidth.
fn bench(world: &SimpleCommunicator, n: usize, path: &Path) -> DynResult {
    let (rank, size) = (world.rank() as usize, world.size() as usize);
    let z0 = n * rank / size;
    let z1 = n * (rank + 1) / size;
    let data: Vec<f64> = (0..(z1 - z0) * n * n).map(|i| i as f64).collect();
    let mut best = f64::INFINITY;
    let reps = 3;
    for _ in 0..reps {
        world.barrier();
        let t0 = mpi::time();
        let pf = ParFile::create(world, path)?;
        let grid = pf.file().create_group("data")?;
        pf.write_boxes_f64(
            &grid,
            "f",
            [n, n, n],
            &[BoxData {
                offset: [z0, 0, 0],
                dims: [z1 - z0, n, n],
                data: &data,
            }],
        )?;
        drop(grid);
        pf.close()?;
        world.barrier();
        best = best.min(mpi::time() - t0);
    }
    if rank == 0 {
        let mb = (n * n * n * 8) as f64 / 1e6;
        println!("bench: {n}^3 f64 = {mb:.1} MB on {size} ranks: best of {reps} {best:.3} s = {:.0} MB/s (create+write+close)", mb / best);
    }
    Ok(())
}
