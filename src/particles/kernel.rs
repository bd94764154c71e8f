//! Weights of the particle–mesh kernels (NGP, CIC, TSC) along one dimension.
//!
//! With s = (x - lo)/dx - 1/2 the particle's position in units of cells, cell centres at
//! integers: NGP takes the nearest cell; CIC the two cells around s with weights 1 - f, f;
//! TSC the nearest cell i and its two neighbours with 1/2 (1/2 - d)^2, 3/4 - d^2,
//! 1/2 (1/2 + d)^2, d = s - i. Weights sum to one.

use super::Kernel;

/// The cells and weights of one particle along one dimension: global cell `first + k`
/// gets `w[k]` for `k < n`.
#[derive(Debug, Clone, Copy)]
pub struct Stencil1 {
    /// Global index of the first cell (may be -1 or n at the domain edges: a ghost cell).
    pub first: i64,
    /// Weights.
    pub w: [f64; 3],
    /// Number of cells.
    pub n: usize,
}

impl Kernel {
    /// How many cells beyond the particle's own the kernel reaches (ghost cells it needs).
    pub fn reach(self) -> usize {
        match self {
            Kernel::Ngp => 0,
            Kernel::Cic | Kernel::Tsc => 1,
        }
    }

    /// The stencil of a particle at `x` in a dimension starting at `lo` with spacing `dx`.
    #[inline(always)]
    pub fn stencil(self, x: f64, lo: f64, dx: f64) -> Stencil1 {
        self.stencil_at((x - lo) / dx - 0.5)
    }

    /// The stencil of a particle at `s` = (x − lo)/dx − 1/2, its position in cells with the
    /// cell centres at integers.
    #[inline(always)]
    pub fn stencil_at(self, s: f64) -> Stencil1 {
        match self {
            Kernel::Ngp => Stencil1 {
                first: (s + 0.5).floor() as i64,
                w: [1.0, 0.0, 0.0],
                n: 1,
            },
            Kernel::Cic => {
                let i0 = s.floor();
                let f = s - i0;
                Stencil1 {
                    first: i0 as i64,
                    w: [1.0 - f, f, 0.0],
                    n: 2,
                }
            }
            Kernel::Tsc => {
                let i = (s + 0.5).floor();
                let d = s - i;
                Stencil1 {
                    first: i as i64 - 1,
                    w: [0.5 * (0.5 - d) * (0.5 - d), 0.75 - d * d, 0.5 * (0.5 + d) * (0.5 + d)],
                    n: 3,
                }
            }
        }
    }
}

/// A stencil for an inactive dimension: the single cell 0 with weight 1.
pub const FLAT: Stencil1 = Stencil1 {
    first: 0,
    w: [1.0, 0.0, 0.0],
    n: 1,
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_sum_to_one_and_reproduce_linear_fields() {
        for k in [Kernel::Ngp, Kernel::Cic, Kernel::Tsc] {
            for &x in &[0.03, 0.5, 0.51, 0.77, 0.999] {
                let st = k.stencil(x, 0.0, 0.1);
                let sum: f64 = st.w[..st.n].iter().sum();
                assert!((sum - 1.0).abs() < 1e-14, "{k:?} {x}");
                if k != Kernel::Ngp {
                    // A linear field f(i) = centre of cell i is interpolated exactly.
                    let val: f64 = (0..st.n)
                        .map(|q| st.w[q] * ((st.first + q as i64) as f64 + 0.5) * 0.1)
                        .sum();
                    assert!((val - x).abs() < 1e-12, "{k:?} at {x}: {val}");
                }
            }
        }
    }
}
