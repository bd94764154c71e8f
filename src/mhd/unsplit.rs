//! The unsplit step of the ionized fluid and its field (`mhd.flux = "hlld"`, in 1D, 2D and
//! 3D): the van Leer predictor–corrector (VL2) of Stone & Gardiner (2009,
//! New Astron. 14, 139) with HLLD face fluxes (Miyoshi & Kusano 2005) and the upwind corner
//! EMFs of Gardiner & Stone (2005, J. Comput. Phys. 205, 509).
//!
//! Why unsplit: with split HLLD sweeps the field is frozen during a fluid sweep and moved by
//! separate advection–constraint steps, so the EMF that moves the field is not the one the
//! face fluxes of the Riemann problems imply. In the Orszag–Tang vortex at 256^2 that leaves
//! a grid-scale odd–even mode of density and pressure under a smooth field, which grows until
//! the pressure turns negative (see docs/physics.md); in 1D it puts Brio–Wu's plateau between
//! the compound wave and the contact 1% high at every resolution. Here the field's EMFs are
//! taken from the same HLLD solutions as the fluid's fluxes, and every direction is advanced
//! at once.
//!
//! One step of `dt`:
//! 1. Predictor: first-order (cell-value) face states of the primitive variables at t^n, with
//!    the face value of the normal field; HLLD fluxes on every face; corner EMFs; the fluid
//!    and the face field advanced by dt/2.
//! 2. Corrector: the primitive variables at t^(n+1/2) reconstructed piecewise linearly with
//!    the scheme's limiter (the normal field again the face value); HLLD fluxes; corner EMFs;
//!    the state at t^n advanced by dt with them.
//!
//! Corner EMFs (Gardiner & Stone's CT-contact): the mean of the four face EMFs around an edge
//! plus the mean of their gradients towards the edge, each gradient taken from the cell
//! upwind of the mass flux through the face (blended linearly, across a narrow band of the
//! mass flux around zero, between the two cells, as Athena++ does), against the cell-centred
//! EMF -v x B. The face field is updated from the edge EMFs by Stokes' theorem, so div B
//! stays at round-off.
//!
//! Layout: the block layout of [`crate::mesh`]: fluid variables `var0 + {RHO, MX, MY, MZ,
//! EN}`, the face field `bv + q` at the lower q-face of each cell. The ghosts of both must be
//! current to the blocks' full depth in every active direction, edges and corners included
//! (the step reads three layers: the corrector's fluxes reach two cells, their EMFs one more
//! across, and the predictor one more). Every pass runs over one flat range of the block
//! array with fixed offsets to the neighbours, so that the loops vectorise and every cell is
//! computed by the same arithmetic whatever block holds it; the positions of the range whose
//! stencils wrap across rows are computed and never used. Only the interior cells and the
//! faces the block owns (the lower faces of its interior cells) are written; the ghosts are
//! left as they were.

use super::hlld::{hlld_flux_mhd, primitive, Prim};
use crate::mesh::BlockGeom;
use crate::rtvd::{Lim, Limiter};

/// Scratch of the step, sized once and reused (block layout).
#[derive(Debug, Default, Clone)]
pub struct UnsplitWork {
    /// The fluid's conserved variables (5) and the face field (3) at t^n.
    u0: Vec<f64>,
    /// The state at t^(n+1/2) (8).
    half: Vec<f64>,
    /// Primitive variables (rho, v_x, v_y, v_z, p, then the cell-centred field B_x, B_y,
    /// B_z) of the stage's state.
    w: Vec<f64>,
    /// The stage's fluid fluxes through the lower faces normal to one direction (5).
    flux: Vec<f64>,
    /// EMF component e on the lower d-faces, at `(3 d + e) len` (the components e != d).
    ef: Vec<f64>,
    /// The upwind weight of the face (1: the mass flux goes up, 0: down), per direction.
    wf: Vec<f64>,
    /// The cell-centred EMF -v x B (3).
    ecc: Vec<f64>,
    /// The EMF on the edges: component e on the edge along e at the lower corner of the
    /// cell in the other two directions (3).
    edge: Vec<f64>,
    /// The new state of the fluid and the face field (8), before it is copied to the
    /// interior.
    unew: Vec<f64>,
    /// The face states of a chunk of faces (8 each, sweep order).
    wl: Vec<f64>,
    wr: Vec<f64>,
}

/// The fluid's floors, applied to the primitive variables of the half step (the final
/// state's floors are the caller's, counted).
#[derive(Debug, Clone, Copy, Default)]
pub struct HalfStepFloors {
    /// Smallest density (0: none).
    pub density: f64,
    /// Smallest thermal pressure (0: none).
    pub pressure: f64,
}

/// What one unsplit step needs to know of the grid and the fluid.
#[derive(Debug, Clone, Copy)]
pub struct UnsplitPar {
    /// Dimensions with more than one cell.
    pub active: [bool; 3],
    /// Cell widths.
    pub dx: [f64; 3],
    /// Adiabatic index of the ionized fluid.
    pub gamma: f64,
    /// The limiter of the corrector's reconstruction.
    pub limiter: Limiter,
    /// Floors of the half-step state.
    pub floors: HalfStepFloors,
}

/// Advances the ionized fluid (variables `var0 ..`) and the face field (variables `bv ..`)
/// of the block array `u` by one unsplit VL2 step of `dt` (see the module comment).
pub fn unsplit_step(
    g: &BlockGeom,
    par: &UnsplitPar,
    u: &mut [f64],
    var0: usize,
    bv: usize,
    dt: f64,
    work: &mut UnsplitWork,
) {
    let len = g.len;
    assert!(u.len() >= (bv + 3) * len && u.len() >= (var0 + 5) * len);
    assert!(
        (0..3).all(|d| !par.active[d] || g.ng[d] >= 4),
        "the unsplit step reads 4 ghost layers"
    );
    let UnsplitWork {
        u0,
        half,
        w,
        flux,
        ef,
        wf,
        ecc,
        edge,
        unew,
        wl,
        wr,
    } = work;
    for (a, n) in [
        (&mut *u0, 8),
        (&mut *half, 8),
        (&mut *w, 8),
        (&mut *flux, 5),
        (&mut *ef, 9),
        (&mut *wf, 3),
        (&mut *ecc, 3),
        (&mut *edge, 3),
        (&mut *unew, 8),
    ] {
        a.resize(n * len, 0.0);
    }
    let st = g.strides();
    let s: [usize; 3] = std::array::from_fn(|d| if par.active[d] { st[d] } else { 0 });
    u0[..5 * len].copy_from_slice(&u[var0 * len..(var0 + 5) * len]);
    u0[5 * len..].copy_from_slice(&u[bv * len..(bv + 3) * len]);
    let mut stage = Stage {
        len,
        s,
        par,
        w,
        flux,
        ef,
        wf,
        ecc,
        edge,
        wl,
        wr,
    };
    // Predictor: first order from t^n over dt/2.
    stage.primitives(u0, false);
    stage.advance(u0, u0, half, 0.5 * dt, dt, false);
    // Corrector: piecewise linear from t^(n+1/2), the state at t^n advanced by dt.
    stage.primitives(half, true);
    stage.advance(half, u0, unew, dt, dt, true);
    // The interior cells and the faces they own.
    for k in g.ng[2]..g.ng[2] + g.n[2] {
        for j in g.ng[1]..g.ng[1] + g.n[1] {
            let r = g.idx(g.ng[0], j, k);
            let row = |v: usize| v * len + r..v * len + r + g.n[0];
            for v in 0..5 {
                u[row(var0 + v)].copy_from_slice(&unew[row(v)]);
            }
            for q in 0..3 {
                u[row(bv + q)].copy_from_slice(&unew[row(5 + q)]);
            }
        }
    }
}

/// The passes of one stage. Each runs over the widest flat range of the block array whose
/// stencil stays inside it.
struct Stage<'a> {
    len: usize,
    s: [usize; 3],
    par: &'a UnsplitPar,
    w: &'a mut Vec<f64>,
    flux: &'a mut Vec<f64>,
    ef: &'a mut Vec<f64>,
    wf: &'a mut Vec<f64>,
    ecc: &'a mut Vec<f64>,
    edge: &'a mut Vec<f64>,
    wl: &'a mut Vec<f64>,
    wr: &'a mut Vec<f64>,
}

impl Stage<'_> {
    /// The primitive variables and the cell-centred EMF of the state `q` (5 fluid
    /// variables, then the face field) at every position (the cell-centred field of the
    /// last layer along an active direction, which lacks its upper face, is its lower face).
    /// With `floor`, the half-step floors raise density and pressure.
    fn primitives(&mut self, q: &[f64], floor: bool) {
        let (len, s, gamma) = (self.len, self.s, self.par.gamma);
        let fl = self.par.floors;
        let w = &mut self.w[..];
        let ecc = &mut self.ecc[..];
        for c in 0..len {
            let b: [f64; 3] = std::array::from_fn(|d| {
                let f = &q[(5 + d) * len..(6 + d) * len];
                if s[d] > 0 && c + s[d] < len {
                    0.5 * (f[c] + f[c + s[d]])
                } else {
                    f[c]
                }
            });
            let u5: [f64; 5] = std::array::from_fn(|v| q[v * len + c]);
            // The sweep order of `primitive` along x is the global order.
            let mut p = primitive(&u5, b, gamma);
            if floor {
                p[0] = p[0].max(fl.density);
                p[4] = p[4].max(fl.pressure);
            }
            for k in 0..8 {
                w[k * len + c] = p[k];
            }
            let (v, bb) = ([p[1], p[2], p[3]], [p[5], p[6], p[7]]);
            ecc[c] = v[2] * bb[1] - v[1] * bb[2];
            ecc[len + c] = v[0] * bb[2] - v[2] * bb[0];
            ecc[2 * len + c] = v[1] * bb[0] - v[0] * bb[1];
        }
    }

    /// `out` = `u0` advanced by `h` with the fluxes and EMFs of the primitive variables in
    /// `self.w` (first order, or piecewise linear with `plm`), whose face field is that of
    /// `q`. `dt` (the whole step) scales the band of the upwind weights.
    fn advance(&mut self, q: &[f64], u0: &[f64], out: &mut [f64], h: f64, dt: f64, plm: bool) {
        let (len, s) = (self.len, self.s);
        let par = *self.par;
        out.copy_from_slice(u0);
        for d in (0..3).filter(|&d| par.active[d]) {
            self.face_fluxes(d, q, plm, dt);
            // The fluid's update along d.
            let (sd, c) = (s[d], h / par.dx[d]);
            let flux = &self.flux[..];
            for v in 0..5 {
                let f = &flux[v * len..(v + 1) * len];
                let o = &mut out[v * len..(v + 1) * len];
                for i in 0..len - sd {
                    o[i] -= c * (f[i + sd] - f[i]);
                }
            }
        }
        self.corner_emfs();
        // The face field by Stokes' theorem: dB_q/dt = -(d_a E_b - d_b E_a), (q, a, b)
        // cyclic.
        let edge = &self.edge[..];
        for qd in 0..3 {
            let (a, b) = ((qd + 1) % 3, (qd + 2) % 3);
            let (eb, ea) = (&edge[b * len..(b + 1) * len], &edge[a * len..(a + 1) * len]);
            let o = &mut out[(5 + qd) * len..(6 + qd) * len];
            let (ca, cb) = (h / par.dx[a], h / par.dx[b]);
            let (sa, sb) = (s[a], s[b]);
            for i in 0..len - sa.max(sb) {
                if sa > 0 {
                    o[i] -= ca * (eb[i + sa] - eb[i]);
                }
                if sb > 0 {
                    o[i] += cb * (ea[i + sb] - ea[i]);
                }
            }
        }
    }

    /// The HLLD fluxes through the lower d-faces (into `flux`), their EMFs (into `ef`) and
    /// upwind weights (into `wf`); the normal field is the face value of `q`.
    fn face_fluxes(&mut self, d: usize, q: &[f64], plm: bool, dt: f64) {
        use crate::rtvd::{MinmodL, MoncenL, SuperbeeL, VanLeerL};
        match (plm, self.par.limiter) {
            (false, _) => self.face_fluxes_lim::<MinmodL, false>(d, q, dt),
            (true, Limiter::VanLeer) => self.face_fluxes_lim::<VanLeerL, true>(d, q, dt),
            (true, Limiter::Minmod) => self.face_fluxes_lim::<MinmodL, true>(d, q, dt),
            (true, Limiter::Moncen) => self.face_fluxes_lim::<MoncenL, true>(d, q, dt),
            (true, Limiter::Superbee) => self.face_fluxes_lim::<SuperbeeL, true>(d, q, dt),
        }
    }

    /// [`Stage::face_fluxes`] with the limiter `L` (piecewise linear states with `PLM`, the
    /// cell values without), in chunks of the flat range: the face states of a chunk into
    /// `wl`, `wr` (sweep order), then the HLLD fluxes of the chunk.
    #[inline(never)]
    fn face_fluxes_lim<L: Lim, const PLM: bool>(&mut self, d: usize, q: &[f64], dt: f64) {
        const CHUNK: usize = 256;
        let (len, s) = (self.len, self.s[d]);
        let par = *self.par;
        let (t1, t2) = ((d + 1) % 3, (d + 2) % 3);
        // Primitive variables in sweep order: rho, v_n, v_t1, v_t2, p, B_n, B_t1, B_t2.
        let map = [0, 1 + d, 1 + t1, 1 + t2, 4, 5 + d, 5 + t1, 5 + t2];
        let w = &self.w[..];
        let bface = &q[(5 + d) * len..(6 + d) * len];
        let (flux, ef, wf) = (&mut self.flux[..], &mut self.ef[..], &mut self.wf[..]);
        let (wl, wr) = (&mut self.wl, &mut self.wr);
        wl.resize(8 * CHUNK, 0.0);
        wr.resize(8 * CHUNK, 0.0);
        let (start, end) = if PLM { (2 * s, len - s) } else { (s, len) };
        let wcoef = 1024.0 * dt / par.dx[d];
        let mut c0 = start;
        while c0 < end {
            let n = CHUNK.min(end - c0);
            for (k, &v) in map.iter().enumerate() {
                let wv = &w[v * len..(v + 1) * len];
                let (ol, or) = (&mut wl[k * CHUNK..k * CHUNK + n], &mut wr[k * CHUNK..k * CHUNK + n]);
                if PLM {
                    let (a, b, cc, e) = (
                        &wv[c0 - 2 * s..c0 - 2 * s + n],
                        &wv[c0 - s..c0 - s + n],
                        &wv[c0..c0 + n],
                        &wv[c0 + s..c0 + s + n],
                    );
                    for i in 0..n {
                        ol[i] = b[i] + 0.5 * L::lim(b[i] - a[i], cc[i] - b[i]);
                        or[i] = cc[i] - 0.5 * L::lim(cc[i] - b[i], e[i] - cc[i]);
                    }
                } else {
                    ol.copy_from_slice(&wv[c0 - s..c0 - s + n]);
                    or.copy_from_slice(&wv[c0..c0 + n]);
                }
            }
            let r = c0..c0 + n;
            let (f_rho, rest) = flux.split_at_mut(len);
            let (f_m, f_en) = rest.split_at_mut(3 * len);
            let (mx, rest) = f_m.split_at_mut(len);
            let (my, mz) = rest.split_at_mut(len);
            let (mn, m1, m2) = match d {
                0 => (mx, my, mz),
                1 => (my, mz, mx),
                _ => (mz, mx, my),
            };
            let (e0, rest) = ef[3 * d * len..(3 * d + 3) * len].split_at_mut(len);
            let (e1, e2) = rest.split_at_mut(len);
            let mut e = [Some(e0), Some(e1), Some(e2)];
            let (et2, et1) = (e[t2].take().unwrap(), e[t1].take().unwrap());
            hlld_chunk(
                wl,
                wr,
                CHUNK,
                &bface[r.clone()],
                par.gamma,
                wcoef,
                [
                    &mut f_rho[r.clone()],
                    &mut mn[r.clone()],
                    &mut m1[r.clone()],
                    &mut m2[r.clone()],
                    &mut f_en[r.clone()],
                    &mut et2[r.clone()],
                    &mut et1[r.clone()],
                    &mut wf[d * len + c0..d * len + c0 + n],
                ],
            );
            c0 += n;
        }
    }

    /// The EMFs on the cell edges from the face EMFs (into `edge`).
    fn corner_emfs(&mut self) {
        let (len, s) = (self.len, self.s);
        let (ef, wf, ecc) = (&self.ef[..], &self.wf[..], &self.ecc[..]);
        let edge = &mut self.edge[..];
        for e in 0..3 {
            let (a, b) = ((e + 1) % 3, (e + 2) % 3);
            let out = &mut edge[e * len..(e + 1) * len];
            let (sa, sb) = (s[a], s[b]);
            let ea = &ef[(3 * a + e) * len..(3 * a + e + 1) * len];
            let eb = &ef[(3 * b + e) * len..(3 * b + e + 1) * len];
            match (sa > 0, sb > 0) {
                (true, true) => {
                    let (wa, wb) = (&wf[a * len..(a + 1) * len], &wf[b * len..(b + 1) * len]);
                    let cc = &ecc[e * len..(e + 1) * len];
                    for i in sa + sb..len {
                        let dl_b =
                            (1.0 - wa[i - sb]) * (eb[i] - cc[i - sb]) + wa[i - sb] * (eb[i - sa] - cc[i - sa - sb]);
                        let dr_b = (1.0 - wa[i]) * (eb[i] - cc[i]) + wa[i] * (eb[i - sa] - cc[i - sa]);
                        let dl_a =
                            (1.0 - wb[i - sa]) * (ea[i] - cc[i - sa]) + wb[i - sa] * (ea[i - sb] - cc[i - sa - sb]);
                        let dr_a = (1.0 - wb[i]) * (ea[i] - cc[i]) + wb[i] * (ea[i - sb] - cc[i - sb]);
                        out[i] = 0.25 * (dl_a + dr_a + dl_b + dr_b + eb[i - sa] + eb[i] + ea[i - sb] + ea[i]);
                    }
                }
                (true, false) => out.copy_from_slice(ea),
                (false, true) => out.copy_from_slice(eb),
                (false, false) => out.fill(0.0),
            }
        }
    }
}

/// The HLLD fluxes of a chunk of faces from their states `wl`, `wr` (8 variables in sweep
/// order, `stride` apart): into `out` the fluxes of density, the normal and the two
/// transverse momenta and energy, the EMFs -F(B_t1) = E_t2 and F(B_t2) = E_t1, and the
/// upwind weight 0.5 + clamp(wcoef F_rho / (rho_L + rho_R), -0.5, 0.5). The outputs are
/// separate arguments, so that the compiler knows they do not overlap and vectorises the
/// loop.
#[inline(never)]
fn hlld_chunk(wl: &[f64], wr: &[f64], stride: usize, bn: &[f64], gamma: f64, wcoef: f64, out: [&mut [f64]; 8]) {
    let n = bn.len();
    let [o0, o1, o2, o3, o4, o5, o6, o7] = out;
    assert!(wl.len() >= 7 * stride + n && wr.len() >= 7 * stride + n && n <= stride);
    let (o0, o1, o2, o3) = (&mut o0[..n], &mut o1[..n], &mut o2[..n], &mut o3[..n]);
    let (o4, o5, o6, o7) = (&mut o4[..n], &mut o5[..n], &mut o6[..n], &mut o7[..n]);
    for i in 0..n {
        // SAFETY (load): k stride + i < 7 stride + n <= the lengths of wl and wr (asserted).
        let load = |a: &[f64]| -> Prim {
            let g = |k: usize| unsafe { *a.get_unchecked(k * stride + i) };
            [g(0), g(1), g(2), g(3), g(4), g(5), g(6), g(7)]
        };
        let (l, r) = (load(wl), load(wr));
        let f = hlld_flux_mhd(&l, &r, bn[i], gamma);
        o0[i] = f[0];
        o1[i] = f[1];
        o2[i] = f[2];
        o3[i] = f[3];
        o4[i] = f[4];
        o5[i] = -f[5];
        o6[i] = f[6];
        let v = wcoef * f[0] / (l[0] + r[0]);
        o7[i] = 0.5 + v.clamp(-0.5, 0.5);
    }
}

#[cfg(test)]
#[path = "tests_unsplit.rs"]
mod tests;
