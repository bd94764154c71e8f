//! The XDMF index of a run's outputs, so ParaView and VisIt open the series as one.

use std::io::Write;
use std::path::Path;

use crate::mesh::Domain;

/// One entry of the index: file name (relative to the index) and simulated time.
#[derive(Debug, Clone)]
pub struct Entry {
    /// File name of the output, relative to the folder of the index.
    pub file: String,
    /// Simulated time of the output.
    pub time: f64,
}

/// Writes the index of `entries` to `path` (atomically: temporary file, then rename).
pub fn write_index(path: &Path, dom: &Domain, fields: &[String], entries: &[Entry]) -> std::io::Result<()> {
    let (nx, ny, nz) = (dom.n[0], dom.n[1], dom.n[2]);
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n <Domain>\n");
    s.push_str("  <Grid Name=\"series\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
    for e in entries {
        s.push_str(&format!("   <Grid Name=\"{}\" GridType=\"Uniform\">\n", e.file));
        s.push_str(&format!("    <Time Value=\"{:.17e}\"/>\n", e.time));
        s.push_str(&format!(
            "    <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"{} {} {}\"/>\n",
            nz + 1,
            ny + 1,
            nx + 1
        ));
        s.push_str("    <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n");
        s.push_str(&format!(
            "     <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">{:e} {:e} {:e}</DataItem>\n",
            dom.lo[2], dom.lo[1], dom.lo[0]
        ));
        s.push_str(&format!(
            "     <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">{:e} {:e} {:e}</DataItem>\n",
            dom.dx[2], dom.dx[1], dom.dx[0]
        ));
        s.push_str("    </Geometry>\n");
        for f in fields {
            s.push_str(&format!(
                "    <Attribute Name=\"{f}\" AttributeType=\"Scalar\" Center=\"Cell\">\n     <DataItem Dimensions=\"{nz} {ny} {nx}\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">{}:/data/grid_0000000000/{f}</DataItem>\n    </Attribute>\n",
                e.file
            ));
        }
        s.push_str("   </Grid>\n");
    }
    s.push_str("  </Grid>\n </Domain>\n</Xdmf>\n");
    let tmp = crate::output::temp_path(path);
    let r = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(s.as_bytes())?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, path)
    })();
    if r.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    r
}
