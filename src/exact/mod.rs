#![allow(dead_code)]
//! Exact (reference) solutions of the hydro tests: used by the integration tests and the
//! speed-against-error study (`piernik-study`).
//!
//! Plain Rust, `std` only.  Two families of solutions are provided:
//!
//! 1. **Exact Riemann solver for the 1-D Euler equations** of an ideal gas
//!    with constant adiabatic index `gamma` (E. F. Toro, *Riemann Solvers and
//!    Numerical Methods for Fluid Dynamics*, 3rd ed., Springer 2009, ch. 4).
//!    The star-region pressure is the root of the pressure function
//!    `f(p) = f_L(p) + f_R(p) + (u_R - u_L)` (Toro eq. 4.5), found by a
//!    Newton iteration (Toro §4.3.2) started from Toro's adaptive guess
//!    (PVRS / two-rarefaction / two-shock, §9.5.1) and converged to machine
//!    precision.  All wave patterns (shock or rarefaction on either side,
//!    contact in between) are handled, and the self-similar solution is
//!    sampled following Toro §4.5.  Vacuum *generation* is not supported: if
//!    the pressure positivity condition (Toro eq. 4.40)
//!    `2/(gamma-1) (c_L + c_R) > u_R - u_L` fails, the solver panics.
//!
//!    API: [`RiemannState`], [`riemann_star`], [`riemann_sample`],
//!    [`riemann_cell_average`] (midpoint sub-sampling, as specified),
//!    [`riemann_cell_average_exact`] (piecewise-exact integration), and the
//!    cached solver object [`ExactRiemann`] (solve once, sample many times —
//!    use it when evaluating on large grids).
//!
//! 2. **Inviscid Burgers equation** `u_t + (u^2/2)_x = 0` on the periodic
//!    domain `[0,1)` with `u0(x) = A sin(2 pi x)`, valid for all `t >= 0`
//!    including after shock formation at `t_s = 1/(2 pi |A|)`, via the
//!    Lax–Oleinik (Hopf–Lax) formula
//!
//!    ```text
//!    u(x,t) = (x - xi*)/t,   xi* = argmin_xi G(xi),
//!    G(xi)  = U0(xi) + (x - xi)^2/(2t),   U0(xi) = -A cos(2 pi xi)/(2 pi).
//!    ```
//!
//!    (P. D. Lax, CPAM 10 (1957) 537; O. A. Oleinik, Usp. Mat. Nauk 12 (1957);
//!    E. Hopf, CPAM 3 (1950) 201; see also L. C. Evans, *PDE*, §3.4.)
//!    Because `u0` has zero mean, `U0` is periodic and the formula holds with
//!    `xi` ranging over the real line.  The minimiser is found *exactly* (to
//!    machine precision) by enumerating all stationary points of `G`, i.e.
//!    the roots of the characteristic equation `x = xi + t u0(xi)`, on every
//!    interval where the characteristic map is monotone increasing (these are
//!    the local minima of `G`, since `G'' = (1 + t u0'(xi))/t`), with a
//!    safeguarded Newton/bisection root finder, and comparing `G` between
//!    them.  Also provided: the Hopf–Lax potential `w = min G` (with
//!    `u = w_x`, giving *exact* cell averages of `u` even across the shock),
//!    and the density of a pressureless dust whose velocity obeys Burgers:
//!    `rho = rho0 / (1 + t u0'(xi*))` (valid before the shock).
//!
//!    API: [`burgers_sine_velocity`], [`burgers_sine_lagrangian`],
//!    [`burgers_sine_potential`], [`burgers_sine_point`],
//!    [`burgers_sine_cell_average`], [`burgers_sine_shock_time`],
//!    [`dust_sine_density`], [`dust_sine_cell_average`].
//!
//! 3. **The Sedov–Taylor point explosion** ([`SedovTaylor`]), checked by [`sedov_self_check`].
//!
//! [`self_check`] runs the key assertions (Toro's star states, Sod wave
//! speeds, exact conservation of the sampled Riemann solution, Burgers
//! invariants and the Fubini–Bessel series, dust mass conservation) in a few
//! milliseconds; the main test suite can call it to validate the reference
//! before using it.
//!
//! Owns the reference solutions only; no MPI, no files, nothing of the grid.

use std::f64::consts::PI;

mod burgers;
mod checks;
mod riemann;
mod sedov;
mod shearing_wave;
mod smoluchowski;

pub use burgers::*;
pub use checks::{self_check, TORO_TESTS};
pub use riemann::*;
pub use sedov::*;
pub use shearing_wave::*;
pub use smoluchowski::*;

const EPS: f64 = f64::EPSILON;

fn check_close(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "exact::self_check: {what}: got {got}, expected {want} (tol {tol})"
    );
}
