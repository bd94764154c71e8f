//! Whole blocks handed from rank to rank when the placement changes: each moving block's
//! words (whatever the caller packs: its fields, its particles) go from its old owner to its
//! new one. All ranks take part; the words per rank pair are agreed by an all-to-all of
//! counts first, then one message per pair that has any.

use mpi::request::scope;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;

/// Tag of the block messages (apart from the ghost and particle exchanges').
const TAG: i32 = 300;

/// Sends the blocks `out` (ids, none of them staying on this rank) to the ranks
/// `new_owner[id]`: `pack(id, buf)` appends a block's words to the message for its new
/// owner. Then `unpack(id, words)` is called for each block this rank receives, in
/// increasing id. Collective: every rank calls it with the same `new_owner`.
pub fn move_blocks(
    comm: &SimpleCommunicator,
    new_owner: &[usize],
    out: &[usize],
    mut pack: impl FnMut(usize, &mut Vec<f64>),
    mut unpack: impl FnMut(usize, &[f64]),
) {
    let n = comm.size() as usize;
    let me = comm.rank() as usize;
    // Per destination: [id, length, words..] for each of its blocks.
    let mut send: Vec<Vec<f64>> = vec![Vec::new(); n];
    for &id in out {
        let r = new_owner[id];
        assert_ne!(r, me, "block {id} moved to the rank that holds it");
        let s = &mut send[r];
        s.push(f64::from_bits(id as u64));
        let at = s.len();
        s.push(0.0);
        pack(id, s);
        s[at] = f64::from_bits((s.len() - at - 1) as u64);
    }
    let counts_out: Vec<u64> = send.iter().map(|s| s.len() as u64).collect();
    let mut counts_in = vec![0u64; n];
    comm.all_to_all_into(&counts_out[..], &mut counts_in[..]);
    for (r, &c) in counts_in.iter().chain(&counts_out).enumerate() {
        assert!(
            c <= i32::MAX as u64,
            "{c} values for one rank pair ({}) exceed one MPI message; use more blocks",
            r % n
        );
    }
    let mut recv: Vec<Vec<f64>> = counts_in.iter().map(|&c| vec![0.0; c as usize]).collect();
    scope(|sc| {
        let mut reqs = Vec::new();
        for (r, b) in recv.iter_mut().enumerate() {
            if !b.is_empty() {
                reqs.push(
                    comm.process_at_rank(r as i32)
                        .immediate_receive_into_with_tag(sc, &mut b[..], TAG),
                );
            }
        }
        let mut sreqs = Vec::new();
        for (r, b) in send.iter().enumerate() {
            if !b.is_empty() {
                sreqs.push(comm.process_at_rank(r as i32).immediate_send_with_tag(sc, &b[..], TAG));
            }
        }
        for q in reqs {
            q.wait();
        }
        for q in sreqs {
            q.wait();
        }
    });
    drop(send);
    let mut got: Vec<(usize, &[f64])> = Vec::new();
    for buf in &recv {
        let mut k = 0;
        while k < buf.len() {
            let id = buf[k].to_bits() as usize;
            let len = buf[k + 1].to_bits() as usize;
            got.push((id, &buf[k + 2..k + 2 + len]));
            k += 2 + len;
        }
    }
    got.sort_unstable_by_key(|g| g.0);
    for (id, words) in got {
        unpack(id, words);
    }
}
