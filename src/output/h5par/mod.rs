//! Collective parallel-HDF5 I/O helpers: one place that knows how to write (and read back)
//! every dataset of an output or restart file through MPI-IO.
//!
//! # Model
//!
//! A [`ParFile`] is one HDF5 file opened with the MPI-IO driver on a communicator. **Every
//! method of `ParFile` is collective**: all ranks of that communicator must call it, in the
//! same order, with the same *global* arguments (file path, group, dataset name, global
//! shape, attribute values). Only the per-rank data (boxes, local slices, ranges) may differ.
//! Skipping a call on one rank hangs the others.
//!
//! Raw-data transfers use `H5FD_MPIO_COLLECTIVE` transfer property lists and raw `H5Dwrite`
//! / `H5Dread` calls with explicit memory and file dataspaces. A rank that has nothing to
//! move in a transfer still calls `H5Dwrite`/`H5Dread` with an empty (`H5Sselect_none`)
//! selection on both dataspaces.
//!
//! # Example
//!
//! ```ignore
//! use piernik_mpi::output::h5par::{attr_str, BoxData, ParFile};
//! let f = ParFile::create(&world, Path::new("out.h5.part"))?;
//! attr_str(f.file(), "problem", "sod")?;                      // same value on all ranks
//! let grid = f.file().create_group("data")?.create_group("grid_0000000000")?;
//! let boxes = [BoxData { offset: [0, 0, x0], dims: [1, 1, nx_local], data: &rho }];
//! f.write_boxes_f64(&grid, "gas_density", [1, 1, nx], &boxes)?;
//! let off = f.write_concat(&f.file().create_group("particles")?, "id", &ids)?;
//! drop(grid);
//! f.close()?;                                                   // before the Universe drops
//! ```
//!
//! # Errors
//!
//! Nothing here panics on an I/O failure. Negative return codes of raw HDF5 calls become
//! [`hdf5::Error`]s carrying the HDF5 error stack. Each collective method ends with an
//! agreement step (an `MPI_Allreduce` of an error flag), so when the operation failed on
//! *any* rank it returns `Err` on *every* rank (the failing rank gets the real error, the
//! others an error saying that another rank failed) — the caller can then exit cleanly on
//! all ranks without deadlocking in the next collective call.
//!
//! # Locking
//!
//! hdf5-metno serialises all HDF5 calls behind one global re-entrant lock. Every raw
//! `hdf5-sys` call in this module runs inside [`hdf5::sync::sync`], which takes that lock
//! (and makes sure the library is initialised, so the `H5P_CLS_*`/`H5T_*` globals are valid).
//! MPI calls are made outside of it.
//!
//! # Lifetime
//!
//! A `ParFile` must be closed or dropped **before the MPI `Universe` is dropped** (before
//! `MPI_Finalize`): closing the file flushes metadata through MPI-IO, and a file still open
//! at finalisation is silently corrupt. Prefer [`ParFile::close`], which reports errors
//! (collectively). The file is opened with the *strong* close degree, so closing or dropping
//! the `ParFile` also closes any `Group`/`Dataset`/`Attribute` handles that are still open
//! in it (they become invalid). Should a `ParFile` nevertheless be dropped after
//! finalisation, it leaks its handles and prints a warning instead of calling into a
//! finalised MPI.

use std::cell::Cell;
use std::ffi::CString;
use std::mem::ManuallyDrop;
use std::os::raw::{c_int, c_void};
use std::path::Path;

use hdf5::{Dataset, Datatype, File, Group, H5Type, Location};
use hdf5_sys::h5::{herr_t, hsize_t};
use hdf5_sys::h5a::{H5Aclose, H5Acreate2, H5Adelete, H5Aexists, H5Awrite};
use hdf5_sys::h5d::{H5Dget_space, H5Dread, H5Dwrite};
use hdf5_sys::h5f::{
    H5F_close_degree_t, H5F_scope_t, H5Fclose, H5Fcreate, H5Fflush, H5Fopen, H5F_ACC_RDONLY, H5F_ACC_TRUNC,
};
use hdf5_sys::h5i::hid_t;
use hdf5_sys::h5p::{
    H5FD_mpio_xfer_t, H5Pclose, H5Pcreate, H5Pset_dxpl_mpio, H5Pset_fapl_mpio, H5Pset_fclose_degree,
    H5P_CLS_DATASET_XFER, H5P_CLS_FILE_ACCESS, H5P_DEFAULT,
};
use hdf5_sys::h5s::{
    H5S_class_t, H5S_seloper_t, H5Sclose, H5Screate, H5Screate_simple, H5Sselect_all, H5Sselect_hyperslab,
    H5Sselect_none,
};
use hdf5_sys::h5t::{H5T_cset_t, H5T_str_t, H5Tclose, H5Tcopy, H5Tset_cset, H5Tset_size, H5Tset_strpad, H5T_C_S1};
use mpi::collective::SystemOperation;
use mpi::raw::AsRaw;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;

mod attrs;

pub use attrs::*;

/// Result type of this module: `hdf5::Result`, with `()` as the default success type.
pub type Result<T = (), E = hdf5::Error> = std::result::Result<T, E>;

// Not bound by hdf5-sys 0.12.5 but present in every parallel HDF5 >= 1.8.10: the transfer
// mode HDF5 actually used for the last H5Dread/H5Dwrite with a given transfer plist.
extern "C" {
    fn H5Pget_mpio_actual_io_mode(plist_id: hid_t, actual_io_mode: *mut c_int) -> herr_t;
}
/// `H5D_MPIO_NO_COLLECTIVE` of `H5D_mpio_actual_io_mode_t`.
const H5D_MPIO_NO_COLLECTIVE: c_int = 0;

/// One rank-local 3-D box to be written into a global dataset.
///
/// `offset` and `dims` are in file order (z, y, x); `data` is C-ordered (x fastest) and has
/// exactly `dims[0] * dims[1] * dims[2]` elements. A box with a zero extent is allowed and
/// moves nothing.
#[derive(Clone, Copy, Debug)]
pub struct BoxData<'a> {
    /// Global index (z, y, x) of the box's first cell.
    pub offset: [usize; 3],
    /// Extent (nz, ny, nx) of the box.
    pub dims: [usize; 3],
    /// The box's values, C order (x fastest), length `dims` product.
    pub data: &'a [f64],
}

/// One rank-local 3-D box to be read from a global dataset (the mutable twin of [`BoxData`]).
#[derive(Debug)]
pub struct BoxDataMut<'a> {
    /// Global index (z, y, x) of the box's first cell.
    pub offset: [usize; 3],
    /// Extent (nz, ny, nx) of the box.
    pub dims: [usize; 3],
    /// Destination buffer, C order (x fastest), length `dims` product.
    pub data: &'a mut [f64],
}

/// A parallel HDF5 file opened with the MPI-IO driver on a (duplicated) communicator.
///
/// All methods are collective over that communicator (see the module documentation).
/// Must be closed or dropped before the MPI `Universe`.
pub struct ParFile {
    file: ManuallyDrop<File>,
    comm: ManuallyDrop<SimpleCommunicator>,
    /// Raw `H5D_mpio_actual_io_mode_t` of the last transfer on this rank, -1 before any.
    last_io_mode: Cell<c_int>,
    /// The file's path, and whether it was created (written) by us.
    path: std::path::PathBuf,
    created: bool,
    /// Whether an operation on the file failed on some rank (see [`ParFile::release_space`]).
    failed: Cell<bool>,
}

/// Owned raw HDF5 identifier, closed with its close function on drop (under the lock).
struct Id {
    id: hid_t,
    close: unsafe extern "C" fn(hid_t) -> herr_t,
}

impl Id {
    /// Wraps `id`, turning a negative id into an error naming `what`.
    fn new(id: hid_t, close: unsafe extern "C" fn(hid_t) -> herr_t, what: &str) -> Result<Self> {
        if id < 0 {
            Err(h5_error(what))
        } else {
            Ok(Self { id, close })
        }
    }
}

impl Drop for Id {
    fn drop(&mut self) {
        let (id, close) = (self.id, self.close);
        hdf5::sync::sync(|| unsafe {
            close(id);
        });
    }
}

/// The current HDF5 error stack as an error, prefixed by the failing call. Call with the
/// HDF5 lock held (right after the failing call).
fn h5_error(what: &str) -> hdf5::Error {
    let stack = hdf5::Error::query().unwrap_or_else(|e| e);
    hdf5::Error::Internal(format!("{what} failed: {stack}"))
}

/// Maps a negative `herr_t`/`htri_t` into an error naming `what`.
fn check(ret: herr_t, what: &str) -> Result<herr_t> {
    if ret < 0 {
        Err(h5_error(what))
    } else {
        Ok(ret)
    }
}

fn internal(msg: String) -> hdf5::Error {
    hdf5::Error::Internal(msg)
}

fn cstring(s: &str, what: &str) -> Result<CString> {
    CString::new(s).map_err(|_| internal(format!("{what} {s:?} contains a NUL byte")))
}

fn path_cstring(path: &Path) -> Result<CString> {
    let s = path
        .to_str()
        .ok_or_else(|| internal(format!("file name {path:?} is not valid UTF-8")))?;
    cstring(s, "file name")
}

fn to_hsize(v: &[usize]) -> Vec<hsize_t> {
    v.iter().map(|&x| x as hsize_t).collect()
}

/// Which part of a dataset one rank moves in one collective transfer.
enum Sel<'s> {
    /// Nothing (H5Sselect_none on both dataspaces).
    None,
    /// The whole dataset (also works for scalar datasets).
    All,
    /// A hyperslab `start`/`count` in the file; the memory buffer is dense `count`.
    Slab { start: &'s [hsize_t], count: &'s [hsize_t] },
}

impl<'s> Sel<'s> {
    /// A slab, or `None` if it holds no element.
    fn slab(start: &'s [hsize_t], count: &'s [hsize_t]) -> Self {
        if count.contains(&0) {
            Sel::None
        } else {
            Sel::Slab { start, count }
        }
    }
}

/// Direction of a transfer, with the buffer.
enum Buf {
    Write(*const c_void),
    Read(*mut c_void),
}

impl ParFile {
    /// Creates (truncating) `path` for collective writing on a duplicate of `comm`.
    ///
    /// Collective. Fails on every rank if it fails on any.
    pub fn create(comm: &SimpleCommunicator, path: &Path) -> Result<ParFile> {
        Self::open_impl(comm, path, true)
    }

    /// Opens an existing `path` read-only (e.g. a restart file) on a duplicate of `comm`.
    ///
    /// Collective. Fails on every rank if it fails on any.
    pub fn open(comm: &SimpleCommunicator, path: &Path) -> Result<ParFile> {
        Self::open_impl(comm, path, false)
    }

    fn open_impl(comm: &SimpleCommunicator, path: &Path, create: bool) -> Result<ParFile> {
        let dup = comm.duplicate();
        let local = Self::h5_open(&dup, path, create);
        let what = if create { "creating" } else { "opening" };
        let agreed = agree_on(&dup, local.as_ref().map(|_| ()).map_err(Clone::clone), || {
            format!("{what} {} failed on another rank", path.display())
        });
        match (agreed, local) {
            (Ok(()), Ok(file)) => Ok(ParFile {
                file: ManuallyDrop::new(file),
                comm: ManuallyDrop::new(dup),
                last_io_mode: Cell::new(-1),
                path: path.to_path_buf(),
                created: create,
                failed: Cell::new(false),
            }),
            (Err(e), _) | (Ok(()), Err(e)) => Err(e),
        }
    }

    fn h5_open(comm: &SimpleCommunicator, path: &Path, create: bool) -> Result<File> {
        let cpath = path_cstring(path)?;
        hdf5::sync::sync(|| unsafe {
            let fapl = Id::new(H5Pcreate(*H5P_CLS_FILE_ACCESS), H5Pclose, "H5Pcreate(FILE_ACCESS)")?;
            // The MPI-IO driver duplicates the communicator; MPI_INFO_NULL: no hints.
            check(
                H5Pset_fapl_mpio(fapl.id, comm.as_raw(), mpi::ffi::RSMPI_INFO_NULL),
                "H5Pset_fapl_mpio",
            )?;
            check(
                H5Pset_fclose_degree(fapl.id, H5F_close_degree_t::H5F_CLOSE_STRONG),
                "H5Pset_fclose_degree",
            )?;
            let fid = if create {
                H5Fcreate(cpath.as_ptr(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.id)
            } else {
                H5Fopen(cpath.as_ptr(), H5F_ACC_RDONLY, fapl.id)
            };
            if fid < 0 {
                let op = if create { "H5Fcreate" } else { "H5Fopen" };
                return Err(h5_error(&format!("{op}({})", path.display())));
            }
            hdf5::from_id::<File>(fid).inspect_err(|_| {
                H5Fclose(fid);
            })
        })
    }

    /// The underlying HDF5 file (also usable as the root `Group`/`Location`).
    ///
    /// Metadata operations through it (creating groups, datasets, attributes) are collective
    /// under parallel HDF5: every rank must make the same calls with the same values.
    pub fn file(&self) -> &File {
        &self.file
    }

    /// The (duplicated) communicator the file lives on.
    pub fn comm(&self) -> &SimpleCommunicator {
        &self.comm
    }

    /// This rank's index in [`ParFile::comm`].
    pub fn rank(&self) -> i32 {
        self.comm.rank()
    }

    /// The number of ranks in [`ParFile::comm`].
    pub fn size(&self) -> i32 {
        self.comm.size()
    }

    /// Whether the last raw-data transfer of this rank was really done collectively by HDF5
    /// (`H5Pget_mpio_actual_io_mode != H5D_MPIO_NO_COLLECTIVE`); `None` before any transfer.
    /// A diagnostic: HDF5 silently falls back to independent I/O in some cases (e.g. when a
    /// datatype conversion is needed).
    pub fn last_io_collective(&self) -> Option<bool> {
        match self.last_io_mode.get() {
            m if m < 0 => None,
            m => Some(m != H5D_MPIO_NO_COLLECTIVE),
        }
    }

    /// Flushes all buffers of the file to storage (`H5Fflush`, global scope). Collective.
    pub fn flush(&self) -> Result {
        let fid = self.file.id();
        let local =
            hdf5::sync::sync(|| unsafe { check(H5Fflush(fid, H5F_scope_t::H5F_SCOPE_GLOBAL), "H5Fflush").map(|_| ()) });
        self.agree(local, "flushing the file")
    }

    /// Closes the file (collectively) and reports whether that worked on all ranks.
    ///
    /// Any handle still open in the file is closed too (strong close degree). The call ends
    /// with an allreduce, so when it returns `Ok` every rank has finished closing and the
    /// file is complete: one rank may rename it into place right away. Prefer this to
    /// dropping the `ParFile`, which cannot report errors.
    pub fn close(self) -> Result {
        self.release_space();
        let mut me = ManuallyDrop::new(self);
        // SAFETY: `me` is never used again and never dropped, so each field is taken once.
        let file = unsafe { ManuallyDrop::take(&mut me.file) };
        let comm = unsafe { ManuallyDrop::take(&mut me.comm) };
        let local = file.close();
        agree_on(&comm, local, || "closing the file failed on another rank".to_owned())
        // `comm` (the duplicate) is freed here.
    }

    /// Allreduce-max of `v` over the communicator.
    fn allmax(&self, v: &[i64]) -> Vec<i64> {
        let mut out = vec![0i64; v.len()];
        self.comm.all_reduce_into(v, &mut out[..], SystemOperation::max());
        out
    }

    fn agree(&self, local: Result, what: &str) -> Result {
        let r = agree_on(&self.comm, local, || format!("{what} failed on another rank"));
        if r.is_err() {
            self.failed.set(true);
        }
        r
    }

    /// After a failed write into a file this process created, empties the file first
    /// (collectively, before the close): a disk that filled up then has room for the metadata
    /// the close still writes, so the close succeeds and HDF5 holds no broken file open (at
    /// MPI_Finalize it would crash on it). The file is garbage anyway; the caller removes it.
    fn release_space(&self) {
        if self.failed.get() && self.created {
            if self.comm.rank() == 0 {
                if let Ok(f) = std::fs::OpenOptions::new().write(true).open(&self.path) {
                    let _ = f.set_len(0);
                }
            }
            self.comm.barrier();
        }
    }

    /// Creates a contiguous dataset `name` in `group` (collective metadata operation).
    fn create_dataset<T: H5Type>(&self, group: &Group, name: &str, shape: &[usize]) -> Result<Dataset> {
        let builder = group.new_dataset::<T>().no_chunk();
        let created = if group.link_exists(name) {
            Err(internal(format!("{name:?} already exists in {:?}", group.name())))
        } else if shape.is_empty() {
            builder.shape(()).create(name)
        } else {
            builder.shape(shape).create(name)
        };
        let created = created.map_err(|e| internal(format!("creating dataset {name:?}: {e}")));
        self.agree(
            created.as_ref().map(|_| ()).map_err(Clone::clone),
            &format!("creating dataset {name:?}"),
        )?;
        created
    }

    /// Opens dataset `path` of the file and returns it with its shape (collective-safe).
    fn open_dataset(&self, path: &str) -> Result<(Dataset, Vec<usize>)> {
        let ds = self
            .file
            .dataset(path)
            .map_err(|e| internal(format!("opening dataset {path:?}: {e}")))?;
        let shape = ds.shape();
        Ok((ds, shape))
    }

    /// One collective raw transfer on `ds` (every rank must call it, with any `sel`).
    fn transfer(&self, ds: &Dataset, mem_type: hid_t, sel: Sel<'_>, buf: Buf) -> Result {
        let dset = ds.id();
        let mut dummy = [0u8; 16]; // valid pointer for ranks that move nothing
        hdf5::sync::sync(|| unsafe {
            let fspace = Id::new(H5Dget_space(dset), H5Sclose, "H5Dget_space")?;
            let mspace = match sel {
                Sel::None => {
                    check(H5Sselect_none(fspace.id), "H5Sselect_none(file)")?;
                    let m = Id::new(H5Screate(H5S_class_t::H5S_SCALAR), H5Sclose, "H5Screate")?;
                    check(H5Sselect_none(m.id), "H5Sselect_none(memory)")?;
                    m
                }
                Sel::All => {
                    check(H5Sselect_all(fspace.id), "H5Sselect_all")?;
                    Id::new(H5Dget_space(dset), H5Sclose, "H5Dget_space")?
                }
                Sel::Slab { start, count } => {
                    check(
                        H5Sselect_hyperslab(
                            fspace.id,
                            H5S_seloper_t::H5S_SELECT_SET,
                            start.as_ptr(),
                            std::ptr::null(),
                            count.as_ptr(),
                            std::ptr::null(),
                        ),
                        "H5Sselect_hyperslab",
                    )?;
                    Id::new(
                        H5Screate_simple(count.len() as c_int, count.as_ptr(), std::ptr::null()),
                        H5Sclose,
                        "H5Screate_simple",
                    )?
                }
            };
            let nothing = matches!(sel, Sel::None);
            let dxpl = Id::new(H5Pcreate(*H5P_CLS_DATASET_XFER), H5Pclose, "H5Pcreate(DATASET_XFER)")?;
            check(
                H5Pset_dxpl_mpio(dxpl.id, H5FD_mpio_xfer_t::H5FD_MPIO_COLLECTIVE),
                "H5Pset_dxpl_mpio",
            )?;
            match buf {
                Buf::Write(p) => {
                    let p = if nothing { dummy.as_ptr().cast() } else { p };
                    check(H5Dwrite(dset, mem_type, mspace.id, fspace.id, dxpl.id, p), "H5Dwrite")?;
                }
                Buf::Read(p) => {
                    let p = if nothing { dummy.as_mut_ptr().cast() } else { p };
                    check(H5Dread(dset, mem_type, mspace.id, fspace.id, dxpl.id, p), "H5Dread")?;
                }
            }
            let mut mode: c_int = -1;
            if H5Pget_mpio_actual_io_mode(dxpl.id, &mut mode) >= 0 {
                self.last_io_mode.set(mode);
            }
            Ok(())
        })
    }

    /// Collectively creates the 3-D f64 dataset `name` of shape `global_shape` (z, y, x) in
    /// `group` and writes every rank's `boxes` into it as hyperslabs.
    ///
    /// Ranks may hold different numbers of boxes, including none: the write is done in
    /// `max over ranks of boxes.len()` rounds of one collective `H5Dwrite` each; a rank
    /// without a box in a round takes part with an empty selection. Boxes are checked first
    /// (`data.len()` equals the `dims` product, box inside `global_shape`) and
    /// `global_shape` must be the same on all ranks; a violation on any rank makes every
    /// rank return `Err` before anything is created. Regions no box covers are left
    /// unwritten (no fill value is written). Overlapping boxes give undefined contents.
    pub fn write_boxes_f64(
        &self,
        group: &Group,
        name: &str,
        global_shape: [usize; 3],
        boxes: &[BoxData<'_>],
    ) -> Result {
        let local = check_boxes(
            boxes.iter().map(|b| (b.offset, b.dims, b.data.len())),
            global_shape,
            &format!("dataset {name:?}"),
        );
        let g = global_shape.map(|x| x as i64);
        let v = self.allmax(&[
            local.is_err() as i64,
            boxes.len() as i64,
            g[0],
            g[1],
            g[2],
            -g[0],
            -g[1],
            -g[2],
        ]);
        local?;
        if v[0] != 0 {
            return Err(internal(format!("writing {name:?}: invalid boxes on another rank")));
        }
        if (0..3).any(|d| v[2 + d] != -v[5 + d]) {
            return Err(internal(format!(
                "writing {name:?}: global_shape differs between ranks (this rank: {global_shape:?})"
            )));
        }
        let ds = self.create_dataset::<f64>(group, name, &global_shape)?;
        let mem_type = Datatype::from_type::<f64>()?;
        let rounds = v[1] as usize;
        let mut first_err: Result = Ok(());
        for r in 0..rounds {
            let res = match boxes.get(r) {
                Some(b) => {
                    let (start, count) = (to_hsize(&b.offset), to_hsize(&b.dims));
                    self.transfer(
                        &ds,
                        mem_type.id(),
                        Sel::slab(&start, &count),
                        Buf::Write(b.data.as_ptr().cast()),
                    )
                }
                None => self.transfer(&ds, mem_type.id(), Sel::None, Buf::Write(std::ptr::null())),
            };
            if first_err.is_ok() {
                first_err = res.map_err(|e| internal(format!("writing {name:?} round {r}: {e}")));
            }
        }
        self.agree(first_err, &format!("writing {name:?}"))
    }

    /// Collectively reads boxes of the existing 3-D dataset `dataset_path` (relative to the
    /// file root, e.g. `"/data/grid_0000000000/gas_density"`) into their buffers.
    ///
    /// Same round logic as [`ParFile::write_boxes_f64`] (ranks may ask for different numbers
    /// of boxes, including none). The stored type is converted to f64 if needed. Returns
    /// `Err` on every rank if the dataset is missing or not 3-D, or a box on any rank does not
    /// fit in it or has a buffer of the wrong length.
    pub fn read_boxes_f64(&self, dataset_path: &str, boxes: &mut [BoxDataMut<'_>]) -> Result {
        let opened = self.open_dataset(dataset_path).and_then(|(ds, shape)| {
            if shape.len() != 3 {
                return Err(internal(format!(
                    "dataset {dataset_path:?} has shape {shape:?}, expected 3-D"
                )));
            }
            let global = [shape[0], shape[1], shape[2]];
            check_boxes(
                boxes.iter().map(|b| (b.offset, b.dims, b.data.len())),
                global,
                &format!("dataset {dataset_path:?}"),
            )?;
            Ok(ds)
        });
        let v = self.allmax(&[opened.is_err() as i64, boxes.len() as i64]);
        let ds = opened?;
        if v[0] != 0 {
            return Err(internal(format!("reading {dataset_path:?} failed on another rank")));
        }
        let mem_type = Datatype::from_type::<f64>()?;
        let mut first_err: Result = Ok(());
        for r in 0..v[1] as usize {
            let res = match boxes.get_mut(r) {
                Some(b) => {
                    let (start, count) = (to_hsize(&b.offset), to_hsize(&b.dims));
                    self.transfer(
                        &ds,
                        mem_type.id(),
                        Sel::slab(&start, &count),
                        Buf::Read(b.data.as_mut_ptr().cast()),
                    )
                }
                None => self.transfer(&ds, mem_type.id(), Sel::None, Buf::Read(std::ptr::null_mut())),
            };
            if first_err.is_ok() {
                first_err = res.map_err(|e| internal(format!("reading {dataset_path:?} round {r}: {e}")));
            }
        }
        self.agree(first_err, &format!("reading {dataset_path:?}"))
    }

    /// Collectively creates the 1-D dataset `name` in `group` holding all ranks' `local`
    /// slices concatenated in rank order, and returns this rank's global offset in it.
    ///
    /// Length = sum of `local.len()` over ranks (`MPI_Allreduce`); offset = exclusive prefix
    /// sum (`MPI_Exscan`, rank 0 set to 0). Ranks with no element still take part; a total of
    /// zero creates an empty dataset (shape `(0,)`) and transfers nothing.
    pub fn write_concat<T: H5Type + Copy>(&self, group: &Group, name: &str, local: &[T]) -> Result<u64> {
        let n = local.len() as u64;
        let mut total = 0u64;
        self.comm.all_reduce_into(&n, &mut total, SystemOperation::sum());
        let mut offset = 0u64;
        self.comm.exclusive_scan_into(&n, &mut offset, SystemOperation::sum());
        if self.comm.rank() == 0 {
            offset = 0; // MPI_Exscan leaves rank 0's result undefined
        }
        let ds = self.create_dataset::<T>(group, name, &[total as usize])?;
        if total == 0 {
            return Ok(0);
        }
        let mem_type = Datatype::from_type::<T>()?;
        let (start, count) = ([offset as hsize_t], [n as hsize_t]);
        let res = self
            .transfer(
                &ds,
                mem_type.id(),
                Sel::slab(&start, &count),
                Buf::Write(local.as_ptr().cast()),
            )
            .map_err(|e| internal(format!("writing {name:?}: {e}")));
        self.agree(res, &format!("writing {name:?}"))?;
        Ok(offset)
    }

    /// Collectively reads elements `start .. start + count` of the existing 1-D dataset
    /// `dataset_path` (relative to the file root).
    ///
    /// **Collective**: every rank must call it (each with its own range; `count = 0` is
    /// fine), it is one collective `H5Dread`. The stored type is converted to `T` if HDF5 can
    /// (in which case HDF5 may do the transfer independently). Returns `Err` on every rank if
    /// the dataset is missing or not 1-D, or any rank's range is out of bounds.
    pub fn read_range<T: H5Type + Copy>(&self, dataset_path: &str, start: u64, count: usize) -> Result<Vec<T>> {
        let opened = self.open_dataset(dataset_path).and_then(|(ds, shape)| {
            if shape.len() != 1 {
                return Err(internal(format!(
                    "dataset {dataset_path:?} has shape {shape:?}, expected 1-D"
                )));
            }
            match start.checked_add(count as u64) {
                Some(end) if end <= shape[0] as u64 => Ok(ds),
                _ => Err(internal(format!(
                    "range {start}+{count} out of bounds of dataset {dataset_path:?} (length {})",
                    shape[0]
                ))),
            }
        });
        let v = self.allmax(&[opened.is_err() as i64, (count > 0) as i64]);
        let ds = opened?;
        if v[0] != 0 {
            return Err(internal(format!("reading {dataset_path:?} failed on another rank")));
        }
        let mut out: Vec<T> = Vec::with_capacity(count);
        if v[1] == 0 {
            return Ok(out);
        }
        let mem_type = Datatype::from_type::<T>()?;
        let (s, c) = ([start as hsize_t], [count as hsize_t]);
        let res = self
            .transfer(
                &ds,
                mem_type.id(),
                Sel::slab(&s, &c),
                Buf::Read(out.as_mut_ptr().cast()),
            )
            .map_err(|e| internal(format!("reading {dataset_path:?}: {e}")));
        self.agree(res, &format!("reading {dataset_path:?}"))?;
        // SAFETY: H5Dread succeeded and filled exactly `count` elements of type T.
        unsafe { out.set_len(count) };
        Ok(out)
    }

    /// Collectively creates a small dataset `name` of `shape` (`&[]` = scalar) in `group`
    /// with content `data` (C order, length = `shape` product), e.g. the GDF grid index
    /// datasets (`/grid_left_index`, shape `(1, 3)`, i64).
    ///
    /// Every rank passes the same `shape` and `data`; rank 0's data is written (one
    /// collective `H5Dwrite` in which rank 0 selects everything and the others nothing).
    pub fn write_small<T: H5Type + Copy>(&self, group: &Group, name: &str, shape: &[usize], data: &[T]) -> Result {
        let n: usize = shape.iter().product();
        let local = if n == data.len() {
            Ok(())
        } else {
            Err(internal(format!(
                "write_small {name:?}: shape {shape:?} needs {n} elements, got {}",
                data.len()
            )))
        };
        self.agree(local, &format!("write_small {name:?}"))?;
        let ds = self.create_dataset::<T>(group, name, shape)?;
        if n == 0 {
            return Ok(());
        }
        let mem_type = Datatype::from_type::<T>()?;
        let sel = if self.comm.rank() == 0 { Sel::All } else { Sel::None };
        let res = self
            .transfer(&ds, mem_type.id(), sel, Buf::Write(data.as_ptr().cast()))
            .map_err(|e| internal(format!("writing {name:?}: {e}")));
        self.agree(res, &format!("writing {name:?}"))
    }
}

impl Drop for ParFile {
    fn drop(&mut self) {
        // SAFETY: fields are taken exactly once, here (close() forgets `self`).
        unsafe {
            if mpi::is_finalized() {
                eprintln!(
                    "h5par: ParFile dropped after MPI_Finalize; the file is not closed properly \
                     (drop or close it before the MPI Universe)"
                );
                // Leak both: closing would call into a finalised MPI.
                return;
            }
            self.release_space();
            ManuallyDrop::drop(&mut self.file);
            ManuallyDrop::drop(&mut self.comm);
        }
    }
}

/// Agreement step: returns `local` if it is an error, an error made by `other` if some
/// other rank failed, `Ok` if every rank succeeded. Collective over `comm`.
fn agree_on(comm: &SimpleCommunicator, local: Result, other: impl FnOnce() -> String) -> Result {
    let flag = local.is_err() as i32;
    let mut any = 0i32;
    comm.all_reduce_into(&flag, &mut any, SystemOperation::max());
    local?;
    if any != 0 {
        return Err(internal(other()));
    }
    Ok(())
}

/// Local validation of (offset, dims, buffer length) boxes against a global 3-D shape.
fn check_boxes(boxes: impl Iterator<Item = ([usize; 3], [usize; 3], usize)>, global: [usize; 3], what: &str) -> Result {
    for (k, (offset, dims, len)) in boxes.enumerate() {
        let n = dims[0].checked_mul(dims[1]).and_then(|x| x.checked_mul(dims[2]));
        if n != Some(len) {
            return Err(internal(format!(
                "{what}: box {k} has dims {dims:?} but a buffer of {len} elements"
            )));
        }
        let fits = (0..3).all(|d| offset[d].checked_add(dims[d]).is_some_and(|e| e <= global[d]));
        if !fits {
            return Err(internal(format!(
                "{what}: box {k} (offset {offset:?}, dims {dims:?}) does not fit in shape {global:?}"
            )));
        }
    }
    Ok(())
}
