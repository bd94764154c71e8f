//! The flux limiters of the second-order correction, as values ([`Limiter::apply`]) and as
//! types ([`Lim`]: a kernel compiled once per limiter has no branch in its inner loops).

pub use crate::config::Limiter;

impl Limiter {
    /// The limited difference of `a` and `b` (zero when they differ in sign).
    #[inline(always)]
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            Limiter::VanLeer => vanleer(a, b),
            Limiter::Minmod => minmod(a, b),
            Limiter::Moncen => moncen(a, b),
            Limiter::Superbee => superbee(a, b),
        }
    }
}

#[inline(always)]
pub(crate) fn vanleer(a: f64, b: f64) -> f64 {
    let p = a * b;
    let r = 2.0 * p / (a + b);
    if p > 0.0 {
        r
    } else {
        0.0
    }
}

#[inline(always)]
pub(crate) fn minmod(a: f64, b: f64) -> f64 {
    let m = a.abs().min(b.abs()).copysign(a);
    if a * b > 0.0 {
        m
    } else {
        0.0
    }
}

#[inline(always)]
pub(crate) fn moncen(a: f64, b: f64) -> f64 {
    let m = (2.0 * a.abs()).min(2.0 * b.abs()).min(0.5 * (a + b).abs()).copysign(a);
    if a * b > 0.0 {
        m
    } else {
        0.0
    }
}

#[inline(always)]
pub(crate) fn superbee(a: f64, b: f64) -> f64 {
    let (aa, ab) = (a.abs(), b.abs());
    let m = (2.0 * aa).min(ab).max(aa.min(2.0 * ab)).copysign(a);
    if a * b > 0.0 {
        m
    } else {
        0.0
    }
}

/// A limiter as a type, so that kernels are compiled once per limiter without a branch in
/// their inner loops.
pub(crate) trait Lim {
    fn lim(a: f64, b: f64) -> f64;
}
pub(crate) struct VanLeerL;
pub(crate) struct MinmodL;
pub(crate) struct MoncenL;
pub(crate) struct SuperbeeL;
impl Lim for VanLeerL {
    #[inline(always)]
    fn lim(a: f64, b: f64) -> f64 {
        vanleer(a, b)
    }
}
impl Lim for MinmodL {
    #[inline(always)]
    fn lim(a: f64, b: f64) -> f64 {
        minmod(a, b)
    }
}
impl Lim for MoncenL {
    #[inline(always)]
    fn lim(a: f64, b: f64) -> f64 {
        moncen(a, b)
    }
}
impl Lim for SuperbeeL {
    #[inline(always)]
    fn lim(a: f64, b: f64) -> f64 {
        superbee(a, b)
    }
}
