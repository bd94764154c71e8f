//! The hydrostatic balance of a stratified shearing box (`shearing_box.vertical_gravity` and
//! `balanced`, isothermal gases): the reference column of [`crate::disk::hydrostatic`]
//! advanced by the step's vertical operators beside the blocks, and its change subtracted
//! from them.

use super::Sim;
use crate::config::FluidKind;
use crate::disk::hydrostatic as hs;
use crate::fluid::Block;
use crate::sweep::{sweep_block, FloorCount, Part};

/// One balanced fluid: its index and its reference column.
#[derive(Debug)]
pub(super) struct Column {
    fluid: usize,
    reference: Block,
    work: Block,
}

/// The reference columns of the scene's balanced fluids (none without vertical gravity).
pub(super) fn columns(setup: &crate::scene::Setup) -> Vec<Column> {
    let Some(sb) = setup
        .cfg
        .shearing_box
        .as_ref()
        .filter(|s| s.vertical_gravity && s.balanced)
    else {
        return Vec::new();
    };
    let dom = &setup.dom;
    setup
        .fluids
        .list
        .iter()
        .enumerate()
        .filter(|(_, f)| f.kind == FluidKind::Isothermal)
        .map(|(fi, f)| {
            let reference = hs::column(dom, f, setup.fluids.nvar, f.cs_iso / sb.omega, -sb.eta_vk);
            Column {
                fluid: fi,
                work: reference.clone(),
                reference,
            }
        })
        .collect()
}

impl Sim<'_> {
    /// Advances each reference column over `dt` as the step advances the blocks (the frame's
    /// forces for half the step, the z sweep, the other half; the x and y sweeps leave a
    /// column that is uniform across them as it is) and subtracts its change from the blocks.
    pub(super) fn balance_hydrostatic(&mut self, dt: f64) {
        if self.hydro.is_empty() {
            return;
        }
        let sb = self.setup.cfg.shearing_box.as_ref().expect("a shearing box");
        let frame = crate::disk::Frame::from_config(sb);
        let (dom, fluids) = (&self.setup.dom, &self.setup.fluids);
        let lim = self.setup.cfg.scheme.limiter();
        let mut floors = FloorCount::default();
        for col in self.hydro.iter_mut() {
            let fl = &fluids.list[col.fluid];
            col.work.u.copy_from_slice(&col.reference.u);
            crate::disk::source::frame_forces(&frame, dom, fluids, &mut col.work, 0.5 * dt, None);
            hs::fill_column_ghosts(&mut col.work, fl, dom.bc[2]);
            sweep_block(
                dom,
                &mut col.work,
                fl,
                2,
                dt,
                lim,
                &mut self.work,
                &mut floors,
                None,
                Part::All,
                &mut || {},
                false,
            );
            crate::disk::source::frame_forces(&frame, dom, fluids, &mut col.work, 0.5 * dt, None);
            for b in self.blocks.iter_mut() {
                hs::subtract_residual(b, fl, &col.reference, &col.work);
            }
        }
    }
}
