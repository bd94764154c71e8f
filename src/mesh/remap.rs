//! Conservative remap of a row of cells by a shift along it: the cell averages of a
//! piecewise-linear reconstruction (monotonized-central slopes) over windows of one cell
//! displaced by a shift that need not be a whole number of cells.
//!
//! Used where cells are moved along y by the shear of a disk: the shear-periodic radial
//! faces, whose images lie shifted by the accumulated shear, and the advection by the
//! background shear flow. The sum of the remapped averages over a periodic row is the sum of
//! the row (the windows tile it), and a linear profile is remapped exactly.

/// The monotonized-central slope of a cell from its value `c` and its neighbours' `l`, `r`.
#[inline]
pub fn mc_slope(l: f64, c: f64, r: f64) -> f64 {
    let (dl, dr) = (c - l, r - c);
    if dl * dr <= 0.0 {
        return 0.0;
    }
    let dc = 0.5 * (r - l);
    let m = (2.0 * dl.abs()).min(2.0 * dr.abs()).min(dc.abs());
    m.copysign(dc)
}

/// The average of the reconstruction of the row `f` (cell `i` read as `f(i)`) over the
/// window of one cell centred at position `j + s` (in cells): for `s = m + phi`,
/// `m = floor(s)`, it covers the upper `1 - phi` of cell `j + m` and the lower `phi` of cell
/// `j + m + 1`, and reads cells `j + m - 1` to `j + m + 2`.
#[inline]
pub fn shifted_average(f: impl Fn(isize) -> f64, j: isize, s: f64) -> f64 {
    let m = s.floor();
    let phi = s - m;
    let a = j + m as isize;
    let (f0, f1, f2, f3) = (f(a - 1), f(a), f(a + 1), f(a + 2));
    if phi == 0.0 {
        return f1;
    }
    let (d1, d2) = (mc_slope(f0, f1, f2), mc_slope(f1, f2, f3));
    // (As f1 + phi (f2 - f1): a uniform row stays the same bits.)
    f1 + phi * (f2 - f1) + 0.5 * phi * (1.0 - phi) * (d1 - d2)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn periodic(row: &[f64]) -> impl Fn(isize) -> f64 + '_ {
        move |i| row[i.rem_euclid(row.len() as isize) as usize]
    }

    #[test]
    fn a_periodic_row_keeps_its_sum_for_any_shift() {
        let n = 37;
        let row: Vec<f64> = (0..n)
            .map(|i| (0.3 * i as f64).sin() + 0.1 * ((i * i) % 7) as f64)
            .collect();
        let sum: f64 = row.iter().sum();
        for s in [-7.25, -1.0, -0.5, 0.0, 0.3, 0.999, 13.6] {
            let out: f64 = (0..n as isize).map(|j| shifted_average(periodic(&row), j, s)).sum();
            assert!((out - sum).abs() < 1e-12 * n as f64, "shift {s}: {out} vs {sum}");
        }
    }

    #[test]
    fn whole_shifts_move_cells_and_linear_rows_are_exact() {
        let row: Vec<f64> = (0..16).map(|i| ((i * 5) % 11) as f64).collect();
        for j in 0..16isize {
            assert_eq!(shifted_average(periodic(&row), j, 3.0), row[((j + 3) % 16) as usize]);
        }
        // A linear profile (cell averages 2 + 0.5 i) away from the row's ends.
        let lin = |i: isize| 2.0 + 0.5 * i as f64;
        for s in [-2.7, -0.4, 0.35, 1.9] {
            let got = shifted_average(lin, 10, s);
            let want = 2.0 + 0.5 * (10.0 + s);
            assert!((got - want).abs() < 1e-13, "shift {s}: {got} vs {want}");
        }
    }

    #[test]
    fn the_remap_of_a_smooth_row_converges_at_second_order() {
        // Shift a sine wave by a fraction of a cell, many times: the mean error of the
        // translated profile falls by about four when the cells halve (the limiter clips the
        // extrema, which the largest error would see).
        let err = |n: usize| {
            let k = 2.0 * std::f64::consts::PI / n as f64;
            let avg = |x0: f64| ((k * (x0 + 0.5)).cos() - (k * (x0 - 0.5)).cos()) / -k;
            let mut row: Vec<f64> = (0..n).map(|i| avg(i as f64)).collect();
            let (s, steps) = (0.37, n);
            for _ in 0..steps {
                row = (0..n as isize)
                    .map(|j| shifted_average(periodic(&row), j, -s))
                    .collect();
            }
            let shift = s * steps as f64;
            (0..n).map(|i| (row[i] - avg(i as f64 - shift)).abs()).sum::<f64>() / n as f64
        };
        let (e1, e2) = (err(64), err(128));
        assert!(e1 < 0.05 && e2 < 0.3 * e1, "errors {e1:e} at 64 cells, {e2:e} at 128");
    }
}
