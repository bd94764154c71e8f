//! The hydrostatic balance of an isothermal gas in the star's vertical gravity:
//! ρ = ρ0 exp(−z²/(2H²)), H = c_s/Ω. The split step (frame forces for half a step, the
//! sweeps, the other half) does not keep this state exactly: the z sweep's pressure flux and
//! the cell-centred gravity differ by the truncation error, and the gas would start moving at
//! about 10⁻³ c_s. Each step the driver advances a reference column (one cell wide, the
//! domain's whole height, ρ0 = 1, at rest but for the gas-alone drift u_y = −ηv_K) by the
//! same operators, and every cell subtracts the column's change, scaled to its own density
//! ([`subtract_residual`]): the balanced state is then kept to round-off, and any departure
//! from it evolves with the scheme's accuracy (Botta et al. 2004 subtract a known
//! equilibrium's discrete residual in the same way).

use crate::config::{Boundary, NG};
use crate::fluid::{Block, Fluid, MX, RHO};
use crate::mesh::{BlockGeom, Domain};

/// The hydrostatic density profile exp(−z²/(2H²)) (midplane density 1).
#[inline]
pub fn density(h: f64, z: f64) -> f64 {
    (-0.5 * z * z / (h * h)).exp()
}

/// The layout of the reference column: one cell in x and y, the domain's cells in z with
/// their ghosts (global z offset 0).
pub fn column_geom(dom: &Domain) -> BlockGeom {
    let n = [1, 1, dom.n[2]];
    let ng = [0, 0, NG];
    let nt = [1, 1, dom.n[2] + 2 * NG];
    BlockGeom {
        id: 0,
        bidx: [0; 3],
        off: [0; 3],
        n,
        ng,
        nt,
        len: nt[2],
    }
}

/// The reference column of fluid `fl` (block variables of `nvar`, the others 0): the
/// hydrostatic profile of scale height `h` at rest, with the gas-alone drift `uy`.
pub fn column(dom: &Domain, fl: &Fluid, nvar: usize, h: f64, uy: f64) -> Block {
    let g = column_geom(dom);
    let mut b = Block::new(g.clone(), nvar);
    for k in g.ng[2]..g.ng[2] + g.n[2] {
        let z = g.x_centre(dom, 2, k);
        let rho = density(h, z);
        b.u[(fl.var0 + RHO) * g.len + k] = rho;
        b.u[(fl.var0 + MX + 1) * g.len + k] = rho * uy;
    }
    b
}

/// Fills the z ghosts of the column's fluid `fl` as the domain's z faces do (periodic: wrap;
/// reflecting: mirror, the vertical momentum reversed; outflow: the edge cell).
pub fn fill_column_ghosts(b: &mut Block, fl: &Fluid, bc: [Boundary; 2]) {
    let g = b.geom.clone();
    let (ng, n, len) = (g.ng[2], g.n[2], g.len);
    for v in 0..fl.nvar {
        let sign = if v == MX + 2 { -1.0 } else { 1.0 };
        let u = &mut b.u[(fl.var0 + v) * len..(fl.var0 + v + 1) * len];
        for q in 0..ng {
            let (lo, hi) = (ng - 1 - q, ng + n + q);
            (u[lo], u[hi]) = match (bc[0], bc[1]) {
                (Boundary::Periodic, _) => (u[ng + n - 1 - q], u[ng + q]),
                _ => {
                    let side = |kind: Boundary, edge: usize, mirror: usize| match kind {
                        Boundary::Reflecting => sign * u[mirror],
                        _ => u[edge],
                    };
                    (side(bc[0], ng, ng + q), side(bc[1], ng + n - 1, ng + n - 1 - q))
                }
            };
        }
    }
}

/// Subtracts from the interior cells of fluid `fl` in block `b` the change of the reference
/// column over the step (`before` and `after`, both in the column's layout), scaled by each
/// cell's density over the column's at its height after the step (a cell of the balanced
/// state gets exactly the column's values back); the horizontal momenta change with the
/// density at the cell's own velocity. An isothermal fluid (no energy variable).
pub fn subtract_residual(b: &mut Block, fl: &Fluid, before: &Block, after: &Block) {
    let g = b.geom.clone();
    let (cl, len) = (before.geom.len, g.len);
    let var = |v: usize| fl.var0 + v;
    for k in g.ng[2]..g.ng[2] + g.n[2] {
        // The column's cell at this height.
        let kc = g.off[2] + k - g.ng[2] + before.geom.ng[2];
        let r1 = after.u[var(RHO) * cl + kc];
        let dr = r1 - before.u[var(RHO) * cl + kc];
        let dmz = after.u[var(MX + 2) * cl + kc] - before.u[var(MX + 2) * cl + kc];
        for j in g.ng[1]..g.ng[1] + g.n[1] {
            for i in g.ng[0]..g.ng[0] + g.n[0] {
                let c = g.idx(i, j, k);
                let rho = b.u[var(RHO) * len + c];
                let a = rho / r1;
                let drho = a * dr;
                for q in 0..2 {
                    let m = b.u[var(MX + q) * len + c];
                    b.u[var(MX + q) * len + c] = m - m / rho * drho;
                }
                b.u[var(MX + 2) * len + c] -= a * dmz;
                b.u[var(RHO) * len + c] = rho - drho;
            }
        }
    }
}
