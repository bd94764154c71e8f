//! The checks of `[shearing_box]` and the stopping time a disk scene gives as Ω t_s
//! (`problem.tau_s`).

use super::*;

impl Config {
    /// With `[shearing_box]` and a problem key `tau_s` (the Stokes number Ω t_s), the constant
    /// stopping time of the particles is tau_s / Ω: filled in when `particles.stopping_time`
    /// is left out, refused when it says otherwise.
    pub(super) fn resolve_stopping_time(&mut self) -> Result<(), RunError> {
        let Some(v) = self.problem.params.get("tau_s") else {
            return Ok(());
        };
        let Some(pc) = self.particles.as_mut() else {
            return Ok(());
        };
        let Some(sb) = &self.shearing_box else {
            if pc.stopping_time.is_none() {
                return input_err(
                    "problem.tau_s gives the stopping time as Omega t_s, which needs a [shearing_box] table (omega, q, \
                     eta_vk); add it, or give particles.stopping_time",
                );
            }
            return Ok(());
        };
        let tau = match v {
            toml::Value::Float(x) => *x,
            toml::Value::Integer(i) => *i as f64,
            other => return input_err(format!("problem.tau_s = {other}: must be a number (Omega t_s)")),
        };
        if !(tau.is_finite() && tau > 0.0) {
            return input_err(format!(
                "problem.tau_s = {tau}: must be a finite number > 0 (Omega t_s)"
            ));
        }
        if !(sb.omega.is_finite() && sb.omega > 0.0) || pc.drag != DragLaw::Constant {
            // Reported by the checks of [shearing_box] and of the problem.
            return Ok(());
        }
        let ts = tau / sb.omega;
        match pc.stopping_time {
            None => pc.stopping_time = Some(ts),
            Some(t) if (t - ts).abs() <= 1e-12 * ts => {}
            Some(t) => {
                return input_err(format!(
                    "particles.stopping_time = {t} contradicts problem.tau_s = {tau} (t_s = tau_s / shearing_box.omega = {ts}): \
                     leave particles.stopping_time out"
                ))
            }
        }
        Ok(())
    }

    /// Checks `[shearing_box]`: Ω > 0, 0 ≤ q < 2, a finite η v_K, no magnetic field, a
    /// periodic radial direction and no azimuthal (y) dimension.
    pub(super) fn validate_shearing_box(&self) -> Result<(), RunError> {
        let Some(sb) = &self.shearing_box else {
            return Ok(());
        };
        if !(sb.omega.is_finite() && sb.omega > 0.0) {
            return input_err(format!(
                "shearing_box.omega = {}: must be a finite number > 0",
                sb.omega
            ));
        }
        if !(sb.q.is_finite() && (0.0..2.0).contains(&sb.q)) {
            return input_err(format!(
                "shearing_box.q = {}: must be in [0, 2) (1.5 for a Keplerian disk; q = 2 has no epicycles)",
                sb.q
            ));
        }
        if !sb.eta_vk.is_finite() {
            return input_err(format!(
                "shearing_box.eta_vk = {}: must be a finite velocity",
                sb.eta_vk
            ));
        }
        if self.mhd.is_some() {
            return input_err(
                "[mhd] with [shearing_box] is not available: the field would need the shear term of the induction \
                 equation and shear-periodic faces for the constrained transport; remove [mhd] or [shearing_box]",
            );
        }
        if let Some(p) = self
            .particles
            .as_ref()
            .filter(|p| p.backreaction && p.drag != DragLaw::Constant)
        {
            return input_err(format!(
                "particles.drag = \"{:?}\" with particles.backreaction = true in [shearing_box]: the frame's coupling of \
                 gas and dust needs one stopping time; use particles.drag = \"constant\"",
                p.drag
            )
            .to_lowercase());
        }
        let n = &self.domain.n;
        if n.len() >= 2 && n[1] > 1 {
            // An azimuthal dimension: shear-periodic radial faces and the shear advection.
            if n[0] < 2 {
                return input_err(format!(
                    "domain.n = {n:?}: an azimuthal (y) dimension in [shearing_box] needs the radial one: give x more \
                     than one cell"
                ));
            }
            if self.boundaries()[1] != [Boundary::Periodic; 2] {
                return input_err(
                    "domain.boundary[1] must be \"periodic\" with [shearing_box]: the azimuthal direction is periodic",
                );
            }
        }
        if sb.vertical_gravity && n.get(2).copied().unwrap_or(1) < 2 {
            return input_err(format!(
                "shearing_box.vertical_gravity = true needs a vertical dimension: domain.n = {n:?} has no z;                  give three entries, e.g. domain.n = [{}, 1, 64]",
                n[0]
            ));
        }
        if n[0] > 1 && self.boundaries()[0] != [Boundary::Periodic; 2] {
            return input_err(
                "domain.boundary[0] must be \"periodic\" with [shearing_box]: the radial faces are shear-periodic, \
                 and with velocities relative to the shear flow they are periodic",
            );
        }
        Ok(())
    }
}
