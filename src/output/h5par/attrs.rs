//! Attributes (HDF5 metadata on a group, dataset or file): scalars, arrays and strings.
//! Creating attributes is a collective metadata operation in parallel HDF5: all ranks must
//! call these with the same location, name and value. They need no communicator and also
//! work on files opened without MPI-IO. An existing attribute of that name is replaced.

use super::*;

/// Writes attribute `name` on `loc` with file and memory type `tid`, dataspace scalar
/// (`dims = None`) or simple 1-D/N-D `dims`, from `buf`.
fn attr_raw(loc: &Location, name: &str, tid: hid_t, dims: Option<&[hsize_t]>, buf: *const c_void) -> Result {
    let cname = cstring(name, "attribute name")?;
    let loc_id = loc.id();
    hdf5::sync::sync(|| unsafe {
        let exists = check(H5Aexists(loc_id, cname.as_ptr()), &format!("H5Aexists({name})"))?;
        if exists > 0 {
            check(H5Adelete(loc_id, cname.as_ptr()), &format!("H5Adelete({name})"))?;
        }
        let space = match dims {
            None => Id::new(H5Screate(H5S_class_t::H5S_SCALAR), H5Sclose, "H5Screate")?,
            Some(d) => Id::new(
                H5Screate_simple(d.len() as c_int, d.as_ptr(), std::ptr::null()),
                H5Sclose,
                "H5Screate_simple",
            )?,
        };
        let attr = Id::new(
            H5Acreate2(loc_id, cname.as_ptr(), tid, space.id, H5P_DEFAULT, H5P_DEFAULT),
            H5Aclose,
            &format!("H5Acreate2({name})"),
        )?;
        check(H5Awrite(attr.id, tid, buf), &format!("H5Awrite({name})"))?;
        Ok(())
    })
}

/// Writes a scalar attribute of any HDF5 type `T` (collective; same value on all ranks).
pub fn attr_scalar<T: H5Type + Copy>(loc: &Location, name: &str, value: T) -> Result {
    let dt = Datatype::from_type::<T>()?;
    attr_raw(loc, name, dt.id(), None, (&value as *const T).cast())
}

/// Writes a 1-D array attribute of any HDF5 type `T` (collective; same values on all ranks).
pub fn attr_array<T: H5Type + Copy>(loc: &Location, name: &str, values: &[T]) -> Result {
    let dt = Datatype::from_type::<T>()?;
    let dummy = [0u8; 16];
    let ptr: *const c_void = if values.is_empty() {
        dummy.as_ptr().cast()
    } else {
        values.as_ptr().cast()
    };
    attr_raw(loc, name, dt.id(), Some(&[values.len() as hsize_t]), ptr)
}

/// Writes a scalar **fixed-length**, NUL-terminated ASCII string attribute (`H5T_C_S1`,
/// size `value.len() + 1`, `H5T_STR_NULLTERM`), as yt's GDF reader needs (it decodes string
/// attributes as bytes; variable-length strings break `yt.load`). `value` must be ASCII
/// without NUL bytes. Collective; same value on all ranks.
pub fn attr_str(loc: &Location, name: &str, value: &str) -> Result {
    if !value.is_ascii() {
        return Err(internal(format!("attribute {name:?}: value {value:?} is not ASCII")));
    }
    let cvalue = cstring(value, &format!("attribute {name:?} value"))?;
    let bytes = cvalue.as_bytes_with_nul();
    let tid = hdf5::sync::sync(|| unsafe {
        let t = Id::new(H5Tcopy(*H5T_C_S1), H5Tclose, "H5Tcopy(H5T_C_S1)")?;
        check(H5Tset_size(t.id, bytes.len()), "H5Tset_size")?;
        check(H5Tset_strpad(t.id, H5T_str_t::H5T_STR_NULLTERM), "H5Tset_strpad")?;
        check(H5Tset_cset(t.id, H5T_cset_t::H5T_CSET_ASCII), "H5Tset_cset")?;
        Ok::<_, hdf5::Error>(t)
    })?;
    attr_raw(loc, name, tid.id, None, bytes.as_ptr().cast())
}

/// Writes a scalar f64 attribute (collective; same value on all ranks).
pub fn attr_f64(loc: &Location, name: &str, value: f64) -> Result {
    attr_scalar(loc, name, value)
}

/// Writes a scalar i64 attribute (collective; same value on all ranks).
pub fn attr_i64(loc: &Location, name: &str, value: i64) -> Result {
    attr_scalar(loc, name, value)
}

/// Writes a scalar u64 attribute (collective; same value on all ranks).
pub fn attr_u64(loc: &Location, name: &str, value: u64) -> Result {
    attr_scalar(loc, name, value)
}

/// Writes a 1-D f64 array attribute (collective; same values on all ranks).
pub fn attr_f64_array(loc: &Location, name: &str, values: &[f64]) -> Result {
    attr_array(loc, name, values)
}

/// Writes a 1-D i64 array attribute (collective; same values on all ranks).
pub fn attr_i64_array(loc: &Location, name: &str, values: &[i64]) -> Result {
    attr_array(loc, name, values)
}

/// Writes a 1-D i32 array attribute (collective; same values on all ranks).
pub fn attr_i32_array(loc: &Location, name: &str, values: &[i32]) -> Result {
    attr_array(loc, name, values)
}

// hsize_t must be able to hold every usize used as an HDF5 extent or offset.
const _: () = assert!(std::mem::size_of::<hsize_t>() >= std::mem::size_of::<usize>());
