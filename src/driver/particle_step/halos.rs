//! The halo copies of the particles: copies of those within reach of each local block's faces
//! into the blocks next to them (periodic and shear-periodic images with their shifts), for
//! the deposits of the back-reaction and the collision search, and the velocities of those
//! copies sent again by their owners when only the velocities have changed since.

use std::time::Instant;

use crate::driver::Sim;
use crate::particles::sticking::Halo;
use crate::particles::{Particle, RECORD};

/// Where each halo copy came from, so that the velocities alone can be sent again: per
/// local copy (source block, particle, target block, place among its copies); per peer the
/// (block, particle) of each record sent, in order, and the (block, place) of each record
/// received.
#[derive(Debug, Default)]
pub(super) struct HaloLinks {
    local: Vec<[u32; 4]>,
    out: Vec<Vec<[u32; 2]>>,
    inp: Vec<Vec<[u32; 2]>>,
}

impl HaloLinks {
    /// No links yet, for `peers` neighbour ranks.
    pub(super) fn new(peers: usize) -> HaloLinks {
        HaloLinks {
            local: Vec::new(),
            out: vec![Vec::new(); peers],
            inp: vec![Vec::new(); peers],
        }
    }
}

impl Sim<'_> {
    /// Copies of the particles within `w[d]` cells of each local block's faces into the
    /// blocks next to them (periodic images with their shift), for the deposits of the
    /// back-reaction and the collision search.
    pub(super) fn collect_halos(&mut self, w: [i64; 3]) {
        let (dom, dec) = (&self.setup.dom, &self.setup.dec);
        let ps = self.parts.as_mut().unwrap();
        for h in ps.halos.iter_mut() {
            h.clear();
        }
        for o in ps.out.iter_mut() {
            o.clear();
        }
        let links = &mut ps.links;
        links.local.clear();
        for l in links.out.iter_mut().chain(links.inp.iter_mut()) {
            l.clear();
        }
        let local = &dec.local_index;
        for li in 0..ps.blocks.len() {
            let g = &dec.blocks[ps.block_ids[li]];
            let p = &ps.blocks[li];
            // The particles that may be near a face first, by a margin of a cell over the
            // exact test below (one loop without branches); then that test and the copies.
            let cand = &mut ps.near;
            cand.clear();
            cand.resize(p.len(), 0);
            for d in (0..3).filter(|&d| dom.active[d]) {
                let (lo, inv_dx) = (dom.lo[d], 1.0 / dom.dx[d]);
                let a = (g.off[d] as i64 + w[d] + 1) as f64;
                let b = ((g.off[d] + g.n[d]) as i64 - w[d] - 1) as f64;
                for (f, &x) in cand.iter_mut().zip(&p.x[d]) {
                    let t = (x - lo) * inv_dx;
                    *f |= (t < a || t >= b) as u8;
                }
            }
            for i in 0..p.len() {
                if cand[i] == 0 {
                    continue;
                }
                let x = [p.x[0][i], p.x[1][i], p.x[2][i]];
                let near = (0..3).any(|d| {
                    if !dom.active[d] {
                        return false;
                    }
                    let c = ((x[d] - dom.lo[d]) / dom.dx[d]).floor() as i64;
                    c - (g.off[d] as i64) < w[d] || (g.off[d] + g.n[d]) as i64 - 1 - c < w[d]
                });
                if !near {
                    continue;
                }
                let mut targets = std::mem::take(&mut ps.shear_targets);
                targets.clear();
                if dom.shear_periodic {
                    let b = ps.block_ids[li];
                    crate::exchange::particles::shear_halo_targets(dom, dec, b, x, w, ps.shear_dy, &mut targets);
                }
                for &(nb, shift) in ps.targets[li].iter().chain(&targets) {
                    let xs = [x[0] + shift[0], x[1] + shift[1], x[2] + shift[2]];
                    if !crate::exchange::particles::in_halo(dom, dec, nb, xs, w) {
                        continue;
                    }
                    let rec = p.get(i);
                    let owner = dec.owner[nb];
                    if owner == self.rank {
                        let to = local[nb];
                        links
                            .local
                            .push([li as u32, i as u32, to as u32, ps.halos[to].len() as u32]);
                        ps.halos[to].push(Halo { p: rec, shift });
                    } else if let Some(k) = ps.peers.index(owner) {
                        links.out[k].push([li as u32, i as u32]);
                        ps.out[k].push(f64::from_bits(nb as u64));
                        ps.out[k].extend_from_slice(&shift);
                        ps.out[k].extend_from_slice(&rec.to_words());
                    }
                }
                ps.shear_targets = targets;
            }
        }
        // (The messages are timed as exchange; the search above is particle work.)
        let t0 = Instant::now();
        ps.peers.exchange(self.comm, &ps.out, &mut ps.inp);
        self.exchange_s += t0.elapsed().as_secs_f64();
        for (buf, links) in ps.inp.iter().zip(ps.links.inp.iter_mut()) {
            for rec in buf.chunks_exact(RECORD + 4) {
                let nb = rec[0].to_bits() as usize;
                let to = local[nb];
                links.push([to as u32, ps.halos[to].len() as u32]);
                ps.halos[to].push(Halo {
                    p: Particle::from_words(&rec[4..]),
                    shift: [rec[1], rec[2], rec[3]],
                });
            }
        }
    }

    /// The velocities of the halo copies of the last [`Sim::collect_halos`] taken again from
    /// their particles, which have not moved or changed otherwise since.
    pub(super) fn refresh_halo_velocities(&mut self) {
        let ps = self.parts.as_mut().unwrap();
        for &[from, i, to, at] in &ps.links.local {
            let p = &ps.blocks[from as usize];
            let i = i as usize;
            ps.halos[to as usize][at as usize].p.v = [p.v[0][i], p.v[1][i], p.v[2][i]];
        }
        for (o, links) in ps.out.iter_mut().zip(&ps.links.out) {
            o.clear();
            for &[from, i] in links {
                let p = &ps.blocks[from as usize];
                let i = i as usize;
                o.extend_from_slice(&[p.v[0][i], p.v[1][i], p.v[2][i]]);
            }
        }
        let t0 = Instant::now();
        ps.peers.exchange(self.comm, &ps.out, &mut ps.inp);
        self.exchange_s += t0.elapsed().as_secs_f64();
        for (buf, links) in ps.inp.iter().zip(&ps.links.inp) {
            assert_eq!(buf.len(), 3 * links.len(), "halo velocities for every halo copy");
            for (v, &[to, at]) in buf.chunks_exact(3).zip(links) {
                ps.halos[to as usize][at as usize].p.v = [v[0], v[1], v[2]];
            }
        }
    }
}
