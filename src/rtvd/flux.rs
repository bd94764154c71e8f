//! The fluxes of the fluid kinds along a sweep and their freezing speeds: what the RTVD
//! kernel splits into right- and left-moving parts.

/// The flux of one fluid kind along the sweep direction, and its freezing speed.
///
/// `u` is in sweep order: density, normal momentum, the two transverse momenta, then (for
/// an adiabatic gas) total energy.
pub trait LineFlux<const N: usize> {
    /// Returns (F(u), c) for one cell; `b` is the cell-centred magnetic field in sweep order
    /// (normal, then the two transverse components; zero for fluids that do not feel it).
    fn flux(&self, u: &[f64; N], b: &[f64; 3]) -> ([f64; N], f64);
    /// Whether the flux reads the magnetic field (which the kernel then packs per cell).
    const MAGNETIC: bool = false;
    /// Whether the kernel guards the positivity of this fluid's states (see
    /// [`LineFlux::admissible`]): a cell whose second-order update would not be admissible
    /// is updated with the first-order fluxes on both its faces.
    const POSITIVITY: bool = false;
    /// Whether the state `u` is physically admissible (positive density and pressure).
    #[inline(always)]
    fn admissible(&self, _u: &[f64; N]) -> bool {
        true
    }
    /// Whether the guard also asks the velocity of an updated cell to lie within the
    /// velocities of the cell and its two neighbours along the sweep before the step (a
    /// discrete maximum principle), and meets it by flux-corrected transport rather than
    /// first-order fluxes: the pressureless fluid, whose velocity nothing bounds but the
    /// velocities it mixes.
    const VELOCITY_BOUND: bool = false;
}

/// Adiabatic ideal gas.
#[derive(Debug, Clone, Copy)]
pub struct Adiabatic {
    /// Adiabatic index.
    pub gamma: f64,
    /// Freezing-speed smoothing (units of c_s).
    pub smooth: f64,
}

/// Isothermal gas.
#[derive(Debug, Clone, Copy)]
pub struct Isothermal {
    /// Sound speed.
    pub cs: f64,
    /// Freezing-speed smoothing (units of c_s).
    pub smooth: f64,
}

/// Pressureless dust.
#[derive(Debug, Clone, Copy)]
pub struct Dust;

/// Ideal gas in a magnetic field (ideal MHD): the fluxes hold the total pressure
/// p + B^2/2 and the magnetic stress and Poynting terms; the field itself is advanced by
/// constrained transport (in the `mhd` module, above this kernel) and is read here
/// cell-centred. The freezing speed bounds the fast magnetosonic speed:
/// sqrt((gamma p + B^2)/rho) in place of c_s.
#[derive(Debug, Clone, Copy)]
pub struct Ionized {
    /// Adiabatic index.
    pub gamma: f64,
    /// Freezing-speed smoothing (units of the fast-speed bound).
    pub smooth: f64,
}

impl LineFlux<5> for Ionized {
    #[inline(always)]
    fn flux(&self, u: &[f64; 5], b: &[f64; 3]) -> ([f64; 5], f64) {
        let [rho, mn, m1, m2, e] = *u;
        let [bn, b1, b2] = *b;
        let ir = 1.0 / rho;
        let (vn, v1, v2) = (mn * ir, m1 * ir, m2 * ir);
        let pb = 0.5 * (bn * bn + b1 * b1 + b2 * b2);
        let ek = 0.5 * (mn * vn + m1 * v1 + m2 * v2);
        let p = (self.gamma - 1.0) * (e - ek - pb);
        let pt = p + pb;
        let cf = ((self.gamma * p + 2.0 * pb) * ir).max(0.0).sqrt();
        let c = freezing(vn, cf, self.smooth);
        let vb = vn * bn + v1 * b1 + v2 * b2;
        (
            [
                mn,
                mn * vn + pt - bn * bn,
                m1 * vn - bn * b1,
                m2 * vn - bn * b2,
                (e + pt) * vn - bn * vb,
            ],
            c,
        )
    }
    const MAGNETIC: bool = true;
}

/// Freezing speed c = c_s + sqrt(v^2 + (s c_s)^2): at least |v| + c_s, smooth in v.
#[inline(always)]
pub fn freezing(v: f64, cs: f64, smooth: f64) -> f64 {
    let a = smooth * cs;
    cs + (v * v + a * a).sqrt()
}

impl LineFlux<5> for Adiabatic {
    #[inline(always)]
    fn flux(&self, u: &[f64; 5], _b: &[f64; 3]) -> ([f64; 5], f64) {
        let [rho, mn, m1, m2, e] = *u;
        let ir = 1.0 / rho;
        let v = mn * ir;
        let ek = 0.5 * (mn * mn + m1 * m1 + m2 * m2) * ir;
        let p = (self.gamma - 1.0) * (e - ek);
        let cs = (self.gamma * p * ir).max(0.0).sqrt();
        let c = freezing(v, cs, self.smooth);
        ([mn, mn * v + p, m1 * v, m2 * v, (e + p) * v], c)
    }
    const POSITIVITY: bool = true;
    #[inline(always)]
    fn admissible(&self, u: &[f64; 5]) -> bool {
        let [rho, mn, m1, m2, e] = *u;
        // The pressure as the health check computes it (`Fluid::pressure`).
        (rho > 0.0) & (2.0 * rho * e > mn * mn + m1 * m1 + m2 * m2)
    }
}

impl LineFlux<4> for Isothermal {
    #[inline(always)]
    fn flux(&self, u: &[f64; 4], _b: &[f64; 3]) -> ([f64; 4], f64) {
        let [rho, mn, m1, m2] = *u;
        let v = mn / rho;
        let p = self.cs * self.cs * rho;
        let c = freezing(v, self.cs, self.smooth);
        ([mn, mn * v + p, m1 * v, m2 * v], c)
    }
}

impl LineFlux<4> for Dust {
    #[inline(always)]
    fn flux(&self, u: &[f64; 4], _b: &[f64; 3]) -> ([f64; 4], f64) {
        let [rho, mn, m1, m2] = *u;
        let v = mn / rho;
        ([mn, mn * v, m1 * v, m2 * v], v.abs())
    }
    const POSITIVITY: bool = true;
    #[inline(always)]
    fn admissible(&self, u: &[f64; 4]) -> bool {
        u[0] > 0.0
    }
    const VELOCITY_BOUND: bool = true;
}
