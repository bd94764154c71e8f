//! Fluid kinds, the layout of their conserved variables, and per-block state.
//!
//! Every fluid stores density, three momentum components (all three even in 1D and 2D, so
//! that a tube along y or z is the same computation as along x) and, if adiabatic, the total
//! energy density. All fluids of a block share one array, variable-major: variable `v` of
//! cell `c` is `u[v * len + c]` (see [`crate::mesh::BlockGeom`]).
//!
//! Owns the fluids' state and its layout. A kernel layer: no MPI, no files; it imports only
//! the configuration and the mesh.

use crate::config::{Config, FluidKind, GasFlux};
use crate::mesh::BlockGeom;

/// Index of density within a fluid's variables.
pub const RHO: usize = 0;
/// Index of the x momentum (y and z follow).
pub const MX: usize = 1;
/// Index of the total energy density (adiabatic only).
pub const EN: usize = 4;

/// One fluid of the scene.
#[derive(Debug, Clone)]
pub struct Fluid {
    /// Name from `[fluids.<name>]`: the prefix of its output fields.
    pub name: String,
    /// Kind of fluid.
    pub kind: FluidKind,
    /// Adiabatic index (adiabatic only; 0 otherwise).
    pub gamma: f64,
    /// Isothermal sound speed (isothermal only; 0 otherwise).
    pub cs_iso: f64,
    /// First variable of this fluid in the block array.
    pub var0: usize,
    /// Number of conserved variables (5 adiabatic, 4 otherwise).
    pub nvar: usize,
    /// Density floor (0 = off).
    pub density_floor: f64,
    /// Pressure floor (0 = off).
    pub pressure_floor: f64,
    /// Freezing-speed smoothing in units of c_s.
    pub freezing_smooth: f64,
    /// The solver of the fluid's sweeps.
    pub solver: Solver,
}

/// The solver of a fluid's sweeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Solver {
    /// The RTVD kernel.
    Rtvd,
    /// MUSCL–Hancock with the HLLC flux (a gas fluid with `scheme.flux = "hllc"`).
    Hllc,
    /// The unsplit VL2 step with HLLD fluxes (the ionized fluid with `mhd.flux = "hlld"`).
    Hlld,
}

impl Fluid {
    /// Pressure from the conserved variables of one cell (0 for dust). For the ionized fluid
    /// `e` is the total energy less the magnetic energy density B^2/2.
    #[inline]
    pub fn pressure(&self, rho: f64, m: [f64; 3], e: f64) -> f64 {
        match self.kind {
            FluidKind::Adiabatic | FluidKind::Ionized => {
                (self.gamma - 1.0) * (e - 0.5 * (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]) / rho)
            }
            FluidKind::Isothermal => self.cs_iso * self.cs_iso * rho,
            FluidKind::Dust => 0.0,
        }
    }

    /// Whether the fluid has a pressure (and so a `_pressure` output field).
    pub fn has_pressure(&self) -> bool {
        self.kind != FluidKind::Dust
    }
}

/// The fluids of a scene and the shared variable layout.
#[derive(Debug, Clone)]
pub struct Fluids {
    /// The fluids, in name order.
    pub list: Vec<Fluid>,
    /// Total number of block variables: those of all fluids, then (with `[mhd]`) the three
    /// face-centred magnetic field components and one scratch variable, the velocity of the
    /// ionized fluid along the direction of the current field step (exchanged with the
    /// field, so that the step needs no fluid variables in its ghosts).
    pub nvar: usize,
    /// First variable of the face-centred magnetic field (B_x; B_y, B_z follow), with `[mhd]`.
    pub mhd: Option<usize>,
}

impl Fluids {
    /// The fluids of a validated scene.
    pub fn from_config(cfg: &Config) -> Fluids {
        let mut list = Vec::new();
        let mut var0 = 0;
        for (name, f) in &cfg.fluids {
            let nvar = if f.kind.has_energy() { 5 } else { 4 };
            list.push(Fluid {
                name: name.clone(),
                kind: f.kind,
                gamma: f.gamma.unwrap_or(0.0),
                cs_iso: f.sound_speed.unwrap_or(0.0),
                var0,
                nvar,
                density_floor: f.density_floor,
                pressure_floor: f.pressure_floor,
                freezing_smooth: f.freezing_smooth,
                solver: match f.kind {
                    FluidKind::Ionized if cfg.mhd.as_ref().is_some_and(|m| m.flux == crate::config::MhdFlux::Hlld) => {
                        Solver::Hlld
                    }
                    FluidKind::Adiabatic | FluidKind::Isothermal if cfg.scheme.flux == GasFlux::Hllc => Solver::Hllc,
                    _ => Solver::Rtvd,
                },
            });
            var0 += nvar;
        }
        let mhd = cfg.mhd.as_ref().map(|_| var0);
        let nvar = var0 + if mhd.is_some() { 4 } else { 0 };
        Fluids { list, nvar, mhd }
    }

    /// The fluid called `name`.
    pub fn get(&self, name: &str) -> Option<&Fluid> {
        self.list.iter().find(|f| f.name == name)
    }

    /// Sign applied to each variable when mirrored across a reflecting face normal to `d`:
    /// -1 for the momentum component along `d`, +1 otherwise.
    pub fn reflect_signs(&self, d: usize) -> Vec<f64> {
        let mut s = vec![1.0; self.nvar];
        for f in &self.list {
            s[f.var0 + MX + d] = -1.0;
        }
        s
    }
}

/// The state of one block: its geometry and all conserved variables, ghosts included.
#[derive(Debug, Clone)]
pub struct Block {
    /// Where the block is and how its arrays are laid out.
    pub geom: BlockGeom,
    /// Conserved variables, variable-major (`u[v * geom.len + cell]`).
    pub u: Vec<f64>,
}

impl Block {
    /// A block of `nvar` variables, all zero.
    pub fn new(geom: BlockGeom, nvar: usize) -> Block {
        let len = geom.len;
        Block {
            geom,
            u: vec![0.0; nvar * len],
        }
    }

    /// The array of variable `v`.
    pub fn var(&self, v: usize) -> &[f64] {
        &self.u[v * self.geom.len..(v + 1) * self.geom.len]
    }

    /// The array of variable `v`, mutable.
    pub fn var_mut(&mut self, v: usize) -> &mut [f64] {
        let l = self.geom.len;
        &mut self.u[v * l..(v + 1) * l]
    }

    /// The cell-centred magnetic field of interior cell `c` from the face field starting at
    /// variable `bvar` (the mean of a cell's two faces along each active dimension).
    #[inline]
    pub fn b_centre(&self, bvar: usize, c: usize) -> [f64; 3] {
        let g = &self.geom;
        let st = g.strides();
        std::array::from_fn(|q| {
            let f = &self.u[(bvar + q) * g.len..(bvar + q + 1) * g.len];
            if g.ng[q] > 0 {
                0.5 * (f[c] + f[c + st[q]])
            } else {
                f[c]
            }
        })
    }

    /// The magnetic energy density B^2/2 of interior cell `c` (0 without a field).
    #[inline]
    pub fn magnetic_energy(&self, mhd: Option<usize>, c: usize) -> f64 {
        mhd.map_or(0.0, |bv| {
            let b = self.b_centre(bv, c);
            0.5 * (b[0] * b[0] + b[1] * b[1] + b[2] * b[2])
        })
    }

    /// Calls `f(i, j, k, flat_index)` for every interior cell, x fastest.
    pub fn for_interior(&self, mut f: impl FnMut(usize, usize, usize, usize)) {
        let g = &self.geom;
        for k in g.ng[2]..g.ng[2] + g.n[2] {
            for j in g.ng[1]..g.ng[1] + g.n[1] {
                for i in g.ng[0]..g.ng[0] + g.n[0] {
                    f(i, j, k, g.idx(i, j, k));
                }
            }
        }
    }
}

impl AsRef<[f64]> for Block {
    fn as_ref(&self) -> &[f64] {
        &self.u
    }
}

impl AsMut<[f64]> for Block {
    fn as_mut(&mut self) -> &mut [f64] {
        &mut self.u
    }
}
