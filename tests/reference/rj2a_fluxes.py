#!/usr/bin/env python3
"""RJ2a's narrow plateaus with three interface fluxes: a reference study.

Ryu & Jones (1995) test 2a at N = 512 has two plateaus of only 12 and 13 cells, between a
rotational discontinuity and a slow shock. piernik-mpi's RTVD scheme (a Jin-Xin relaxation
whose freezing speed is the fast speed: a Rusanov-class dissipation on every wave) holds them
to 3.0% and 1.8% (tests/mhd.rs), against the 2% asked for; with `[mhd] flux = "hlld"` (HLLD
fluid sweeps, the same constrained-transport field steps) to 1.5% and 1.2%. This script runs the same tube
with a small independent 1D finite-volume MHD solver (numpy; piecewise-linear reconstruction
of the primitive variables, SSP-RK2 or MUSCL-Hancock, CFL 0.8) and three interface fluxes --
Rusanov (local Lax-Friedrichs), HLL (Davis speeds) and HLLD (Miyoshi & Kusano 2005, J. Comput.
Phys. 208, 315) -- and scores every run with the metric of tests/mhd.rs: the middle cell of
every exact plateau of at least 8 cells, each quantity's deviation relative to the largest
magnitude of that quantity over the tube.

The exact solution is Dai & Woodward's (1994) tabulated states and wave speeds (five digits),
as in tests/common/mhd_exact.rs (rj2a_published); all of RJ2a's waves are discontinuities.

    python3 tests/reference/rj2a_fluxes.py              # N = 512 and 1024, ~30 s, one core
    python3 tests/reference/rj2a_fluxes.py --piernik out/rj2a/rj2a_0001.h5 ...
                                                        # score piernik-mpi outputs instead (h5py)
"""
import sys

import numpy as np

NG = 2


# ---------------------------------------------------------------- state conversions
def prim2cons(W, Bx, g):
    rho, vx, vy, vz, p, By, Bz = W
    U = np.empty_like(W)
    U[0] = rho
    U[1] = rho * vx
    U[2] = rho * vy
    U[3] = rho * vz
    U[4] = p / (g - 1) + 0.5 * rho * (vx * vx + vy * vy + vz * vz) + 0.5 * (Bx * Bx + By * By + Bz * Bz)
    U[5] = By
    U[6] = Bz
    return U


def cons2prim(U, Bx, g):
    rho = U[0]
    vx, vy, vz = U[1] / rho, U[2] / rho, U[3] / rho
    By, Bz = U[5], U[6]
    p = (g - 1) * (U[4] - 0.5 * rho * (vx * vx + vy * vy + vz * vz) - 0.5 * (Bx * Bx + By * By + Bz * Bz))
    return np.array([rho, vx, vy, vz, p, By, Bz])


def phys_flux(W, U, Bx):
    rho, vx, vy, vz, p, By, Bz = W
    pt = p + 0.5 * (Bx * Bx + By * By + Bz * Bz)
    vB = vx * Bx + vy * By + vz * Bz
    F = np.empty_like(U)
    F[0] = rho * vx
    F[1] = U[1] * vx + pt - Bx * Bx
    F[2] = U[2] * vx - Bx * By
    F[3] = U[3] * vx - Bx * Bz
    F[4] = (U[4] + pt) * vx - Bx * vB
    F[5] = By * vx - Bx * vy
    F[6] = Bz * vx - Bx * vz
    return F


def cfast(W, Bx, g):
    rho, p, By, Bz = W[0], W[4], W[5], W[6]
    a2 = g * p / rho
    b2 = (Bx * Bx + By * By + Bz * Bz) / rho
    bx2 = Bx * Bx / rho
    return np.sqrt(0.5 * (a2 + b2 + np.sqrt(np.maximum((a2 + b2) ** 2 - 4 * a2 * bx2, 0.0))))


# ---------------------------------------------------------------- Riemann solvers
def flux_rusanov(WL, WR, Bx, g):
    UL, UR = prim2cons(WL, Bx, g), prim2cons(WR, Bx, g)
    FL, FR = phys_flux(WL, UL, Bx), phys_flux(WR, UR, Bx)
    s = np.maximum(np.abs(WL[1]) + cfast(WL, Bx, g), np.abs(WR[1]) + cfast(WR, Bx, g))
    return 0.5 * (FL + FR) - 0.5 * s * (UR - UL)


def flux_hll(WL, WR, Bx, g):
    UL, UR = prim2cons(WL, Bx, g), prim2cons(WR, Bx, g)
    FL, FR = phys_flux(WL, UL, Bx), phys_flux(WR, UR, Bx)
    cL, cR = cfast(WL, Bx, g), cfast(WR, Bx, g)
    SL = np.minimum(WL[1] - cL, WR[1] - cR)   # Davis
    SR = np.maximum(WL[1] + cL, WR[1] + cR)
    SLm = np.minimum(SL, 0.0)
    SRp = np.maximum(SR, 0.0)
    return (SRp * FL - SLm * FR + SRp * SLm * (UR - UL)) / (SRp - SLm)


def flux_hlld(WL, WR, Bx, g):
    """HLLD of Miyoshi & Kusano (2005), JCP 208, 315."""
    UL, UR = prim2cons(WL, Bx, g), prim2cons(WR, Bx, g)
    FL, FR = phys_flux(WL, UL, Bx), phys_flux(WR, UR, Bx)
    rL, uL, vL, wL, pL, ByL, BzL = WL
    rR, uR, vR, wR, pR, ByR, BzR = WR
    eL, eR = UL[4], UR[4]
    Bx2 = Bx * Bx
    ptL = pL + 0.5 * (Bx2 + ByL ** 2 + BzL ** 2)
    ptR = pR + 0.5 * (Bx2 + ByR ** 2 + BzR ** 2)
    cL, cR = cfast(WL, Bx, g), cfast(WR, Bx, g)
    cmax = np.maximum(cL, cR)
    SL = np.minimum(uL, uR) - cmax                      # eq. (67)
    SR = np.maximum(uL, uR) + cmax
    sdL, sdR = SL - uL, SR - uR
    den = sdR * rR - sdL * rL
    SM = (sdR * rR * uR - sdL * rL * uL - ptR + ptL) / den                    # (38)
    pts = (sdR * rR * ptL - sdL * rL * ptR + rL * rR * sdR * sdL * (uR - uL)) / den  # (41)

    def star(r, u, v, w, By, Bz, e, pt, S, sd):
        rs = r * sd / (S - SM)                                                 # (43)
        d = r * sd * (S - SM) - Bx2
        degen = np.abs(d) < 1e-8 * pts                                         # degenerate guard
        dsafe = np.where(degen, 1.0, d)
        vs = np.where(degen, v, v - Bx * By * (SM - u) / dsafe)                # (44)
        ws = np.where(degen, w, w - Bx * Bz * (SM - u) / dsafe)                # (46)
        fac = (r * sd * sd - Bx2) / dsafe
        Bys = np.where(degen, By, By * fac)                                    # (45)
        Bzs = np.where(degen, Bz, Bz * fac)                                    # (47)
        vBs = SM * Bx + vs * Bys + ws * Bzs
        vB = u * Bx + v * By + w * Bz
        es = (sd * e - pt * u + pts * SM + Bx * (vB - vBs)) / (S - SM)         # (48)
        return rs, vs, ws, Bys, Bzs, es, vBs

    rsL, vsL, wsL, BysL, BzsL, esL, vBsL = star(rL, uL, vL, wL, ByL, BzL, eL, ptL, SL, sdL)
    rsR, vsR, wsR, BysR, BzsR, esR, vBsR = star(rR, uR, vR, wR, ByR, BzR, eR, ptR, SR, sdR)
    sqL, sqR = np.sqrt(rsL), np.sqrt(rsR)
    SLs = SM - np.abs(Bx) / sqL                                                # (51)
    SRs = SM + np.abs(Bx) / sqR
    sgn = np.sign(Bx)
    isq = 1.0 / (sqL + sqR)
    vss = (sqL * vsL + sqR * vsR + (BysR - BysL) * sgn) * isq                  # (59)
    wss = (sqL * wsL + sqR * wsR + (BzsR - BzsL) * sgn) * isq                  # (60)
    Byss = (sqL * BysR + sqR * BysL + sqL * sqR * (vsR - vsL) * sgn) * isq     # (61)
    Bzss = (sqL * BzsR + sqR * BzsL + sqL * sqR * (wsR - wsL) * sgn) * isq     # (62)
    vBss = SM * Bx + vss * Byss + wss * Bzss
    essL = esL - sqL * (vBsL - vBss) * sgn                                     # (63)
    essR = esR + sqR * (vBsR - vBss) * sgn

    def U_of(r, v, w, By, Bz, e):
        return np.array([r, r * SM, r * v, r * w, e, By, Bz])

    UsL = U_of(rsL, vsL, wsL, BysL, BzsL, esL)
    UsR = U_of(rsR, vsR, wsR, BysR, BzsR, esR)
    if Bx == 0.0:   # ** states collapse onto * states (SL* = SR* = SM)
        UssL, UssR = UsL, UsR
    else:
        UssL = U_of(rsL, vss, wss, Byss, Bzss, essL)
        UssR = U_of(rsR, vss, wss, Byss, Bzss, essR)
    FsL = FL + SL * (UsL - UL)                                                 # (64)
    FsR = FR + SR * (UsR - UR)
    FssL = FsL + SLs * (UssL - UsL)                                            # (65)
    FssR = FsR + SRs * (UssR - UsR)
    F = np.where(SL > 0, FL,
        np.where(SLs >= 0, FsL,
        np.where(SM >= 0, FssL,
        np.where(SRs >= 0, FssR,
        np.where(SR >= 0, FsR, FR)))))
    return F


FLUXES = dict(rusanov=flux_rusanov, hll=flux_hll, hlld=flux_hlld)


# ---------------------------------------------------------------- limiters
def _minmod(a, b):
    return np.where(a * b > 0, np.sign(a) * np.minimum(np.abs(a), np.abs(b)), 0.0)


def lim_minmod(dL, dR):
    return _minmod(dL, dR)


def lim_vanleer(dL, dR):
    prod = dL * dR
    return np.where(prod > 0, 2 * prod / np.where(prod > 0, dL + dR, 1.0), 0.0)


def lim_mc(dL, dR):
    c = 0.5 * (dL + dR)
    m = np.minimum(np.minimum(2 * np.abs(dL), 2 * np.abs(dR)), np.abs(c))
    return np.where(dL * dR > 0, np.sign(c) * m, 0.0)


LIMITERS = dict(minmod=lim_minmod, vanleer=lim_vanleer, mc=lim_mc)


# ---------------------------------------------------------------- scheme
def fill_ghosts(U):
    U[:, :NG] = U[:, NG:NG + 1]
    U[:, -NG:] = U[:, -NG - 1:-NG]
    return U


def slopes(W, lim):
    """Limited slopes for cells 1..n-2 (needs neighbours)."""
    dL = W[:, 1:-1] - W[:, :-2]
    dR = W[:, 2:] - W[:, 1:-1]
    return lim(dL, dR)


def rhs(U, dx, Bx, g, flux, lim):
    """-(F_{i+1/2}-F_{i-1/2})/dx for interior cells, RK variant."""
    U = fill_ghosts(U)
    W = cons2prim(U, Bx, g)
    dW = slopes(W, lim)                       # cells 1 .. n-2
    Wc = W[:, 1:-1]
    WLf = Wc + 0.5 * dW                       # right face value of cell -> left state
    WRf = Wc - 0.5 * dW                       # left face value of cell  -> right state
    F = flux(WLf[:, :-1], WRf[:, 1:], Bx, g)  # interfaces between cells (1,2)..(n-3,n-2)
    L = np.zeros_like(U)
    L[:, NG:-NG] = -(F[:, 1:] - F[:, :-1]) / dx
    return L


def step_mh(U, dt, dx, Bx, g, flux, lim):
    U = fill_ghosts(U)
    W = cons2prim(U, Bx, g)
    dW = slopes(W, lim)
    Wc = W[:, 1:-1]
    Wm, Wp = Wc - 0.5 * dW, Wc + 0.5 * dW
    Um, Up = prim2cons(Wm, Bx, g), prim2cons(Wp, Bx, g)
    dF = phys_flux(Wp, Up, Bx) - phys_flux(Wm, Um, Bx)
    Um = Um - 0.5 * dt / dx * dF
    Up = Up - 0.5 * dt / dx * dF
    Wm, Wp = cons2prim(Um, Bx, g), cons2prim(Up, Bx, g)
    F = flux(Wp[:, :-1], Wm[:, 1:], Bx, g)
    Un = U.copy()
    Un[:, NG:-NG] -= dt / dx * (F[:, 1:] - F[:, :-1])
    return fill_ghosts(Un)


def max_speed(U, Bx, g):
    W = cons2prim(U, Bx, g)
    return np.max(np.abs(W[1]) + cfast(W, Bx, g))




def run(WLs, WRs, Bx, g, N, tend, flux, lim, integ, cfl=0.8, x0=0.5):
    """The tube on N cells of [0, 1] to tend; returns the primitive state (7 x N)."""
    dx = 1.0 / N
    xc = (np.arange(-NG, N + NG) + 0.5) * dx
    W = np.array([np.where(xc < x0, WLs[k], WRs[k]) for k in range(7)])
    U = fill_ghosts(prim2cons(W, Bx, g))
    F, L = FLUXES[flux], LIMITERS[lim]
    t = 0.0
    while t < tend * (1 - 1e-14):
        dt = min(cfl * dx / max_speed(U, Bx, g), tend - t)
        if integ == 'rk2':
            U1 = U + dt * rhs(U, dx, Bx, g, F, L)
            U = fill_ghosts(0.5 * (U + U1 + dt * rhs(U1, dx, Bx, g, F, L)))
        else:
            U = step_mh(U, dt, dx, Bx, g, F, L)
        t += dt
        if not np.all(np.isfinite(U)):
            raise FloatingPointError(f'{flux}/{lim}/{integ}: not finite at t = {t}')
    return cons2prim(U, Bx, g)[:, NG:-NG]


# ---------------------------------------------------------------- RJ2a and its exact solution
GAMMA = 5.0 / 3.0
F4P = 1.0 / np.sqrt(4.0 * np.pi)
BX = 2.0 * F4P
LEFT = [1.08, 1.2, 0.01, 0.5, 0.95, 3.6 * F4P, 2.0 * F4P]
RIGHT = [1.0, 0.0, 0.0, 0.0, 1.0, 4.0 * F4P, 2.0 * F4P]
NAMES = ['rho', 'vx', 'vy', 'vz', 'p', 'By', 'Bz']


def exact(x, t=0.2, xd=0.5):
    """Dai & Woodward's RJ2a states (rho, vx, vy, vz, p, By, Bz) at the points x."""
    sp = lambda v: xd + v * t
    edges = [sp(1.2 - 2.3305 / 1.08), sp(0.60588 - 1.0 / np.sqrt(np.pi * 1.4903)),
             sp(0.60588 - 0.51594 / 1.4903), sp(0.57538), sp(0.53432 + 0.48144 / 1.309),
             sp(0.53432 + 1.0 / np.sqrt(np.pi * 1.309)), sp(2.2638)]
    st = lambda r, vx, vy, vz, p, by, bz: [r, vx, vy, vz, p, by * F4P, bz * F4P]
    states = np.array([
        st(1.08, 1.2, 0.01, 0.5, 0.95, 3.6, 2.0),
        st(1.4903, 0.60588, 0.11235, 0.55686, 1.6558, 5.0987, 2.8326),
        st(1.4903, 0.60588, 0.22157, 0.30125, 1.6558, 5.5713, 1.7264),
        st(1.6343, 0.57538, 0.047601, 0.24734, 1.9317, 5.0074, 1.5517),
        st(1.4735, 0.57538, 0.047601, 0.24734, 1.9317, 5.0074, 1.5517),
        st(1.3090, 0.53432, -0.18411, 0.17554, 1.5844, 5.7083, 1.7689),
        st(1.3090, 0.53432, -0.094572, -0.047286, 1.5844, 5.3452, 2.6726),
        st(1.0, 0.0, 0.0, 0.0, 1.0, 4.0, 2.0)])
    return states[np.searchsorted(edges, x)], np.searchsorted(edges, x)


def score(W):
    """Per plateau of >= 8 cells: (width, x of its middle cell, largest deviation, quantity)."""
    n = W.shape[1]
    x = (np.arange(n) + 0.5) / n
    ex, region = exact(x)
    scale = np.max(np.abs(W), axis=1)
    out = []
    for r in range(8):
        cells = np.nonzero(region == r)[0]
        if len(cells) >= 8:
            c = (cells[0] + cells[-1]) // 2
            dev = np.abs(W[:, c] - ex[c]) / scale
            out.append((len(cells), x[c], dev.max(), NAMES[int(dev.argmax())]))
    return out


def line(label, W):
    s = score(W)
    # The two narrowest plateaus (12 and 13 cells at N = 512), in order along x.
    two = sorted(sorted(range(len(s)), key=lambda i: s[i][0])[:2])
    narrow = [s[i] for i in two]
    wide = max(s[i][2] for i in range(len(s)) if i not in two)
    cols = '  '.join(f'{100 * p[2]:5.2f}% {p[3]:3s} ({p[0]} cells)' for p in narrow)
    ok = 'yes' if all(p[2] < 0.02 for p in s) else 'no'
    print(f'{label:28s} {cols}   wide {100 * wide:4.2f}%   all < 2%: {ok}')


def piernik(path):
    import h5py
    names = ['density', 'velocity_x', 'velocity_y', 'velocity_z', 'pressure',
             'magnetic_field_y', 'magnetic_field_z']
    with h5py.File(path, 'r') as f:
        grid = f['data/grid_0000000000']
        fluid = [k[:-len('_density')] for k in grid if k.endswith('_density')][0]
        q = lambda n: grid[n] if n in grid else grid[f'{fluid}_{n}']
        return np.array([np.asarray(q(n)).ravel() for n in names])


if __name__ == '__main__':
    args = sys.argv[1:]
    if '--piernik' in args:
        for p in args[args.index('--piernik') + 1:]:
            W = piernik(p)
            line(f'{p} (N={W.shape[1]})', W)
        sys.exit(0)
    for n in (512, 1024):
        print(f'N = {n}: the two narrowest plateaus, the largest deviation on the others')
        for flux in ('rusanov', 'hll', 'hlld'):
            for lim in ('minmod', 'vanleer', 'mc'):
                for integ in ('rk2', 'mh'):
                    line(f'  {flux}/{lim}/{integ}', run(LEFT, RIGHT, BX, GAMMA, n, 0.2, flux, lim, integ))
