//! The checks of a scene's values that serde's types do not express: ranges, keys that need
//! each other, and combinations that are refused (each with a message naming the key and
//! the fix).

use super::*;

impl Config {
    /// Checks the values of the sections (called by [`Config::from_tree`]).
    pub(super) fn validate(&self) -> Result<(), RunError> {
        let d = &self.domain;
        let nd = d.n.len();
        if !(1..=3).contains(&nd) {
            return input_err(format!(
                "domain.n = {:?}: give 1 to 3 entries (cells per dimension)",
                d.n
            ));
        }
        for (i, &n) in d.n.iter().enumerate() {
            if n < 1 {
                return input_err(format!("domain.n[{i}] = {n}: cells per dimension must be >= 1"));
            }
            if n > 1 << 20 {
                return input_err(format!("domain.n[{i}] = {n}: more than 2^20 cells in one dimension"));
            }
        }
        let cells: f64 = d.n.iter().map(|&n| n as f64).product();
        if cells > 2e10 {
            return input_err(format!(
                "domain.n = {:?}: {cells:.3e} cells would need about {:.0} GiB; reduce the resolution",
                d.n,
                cells * 8.0 * 12.0 / (1u64 << 30) as f64
            ));
        }
        for (key, v) in [("lo", &d.lo), ("hi", &d.hi)] {
            if v.len() != nd {
                return input_err(format!(
                    "domain.{key} has {} entries but domain.n has {nd}: give one per dimension",
                    v.len()
                ));
            }
            if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return input_err(format!("domain.{key}[{i}] = {x}: must be a finite number"));
            }
        }
        for i in 0..nd {
            if d.lo[i] >= d.hi[i] {
                return input_err(format!(
                    "domain.lo[{i}] = {} is not below domain.hi[{i}] = {}: lo must be < hi",
                    d.lo[i], d.hi[i]
                ));
            }
        }
        if d.boundary.len() != nd {
            return input_err(format!(
                "domain.boundary has {} entries but domain.n has {nd}: give one per dimension",
                d.boundary.len()
            ));
        }
        for (i, b) in d.boundary.iter().enumerate() {
            if let BoundarySpec::Faces([a, b]) = b {
                if (*a == Boundary::Periodic) != (*b == Boundary::Periodic) {
                    return input_err(format!(
                        "domain.boundary[{i}]: periodic must be set on both faces of a dimension"
                    ));
                }
            }
        }
        if let Some(b) = &d.blocks {
            if b.len() != nd {
                return input_err(format!(
                    "domain.blocks has {} entries but domain.n has {nd}: give one per dimension",
                    b.len()
                ));
            }
            for i in 0..nd {
                if b[i] < 1 || !d.n[i].is_multiple_of(b[i]) {
                    let ok: Vec<String> = (1..=d.n[i])
                        .filter(|&k| d.n[i].is_multiple_of(k) && (d.n[i] == 1 || d.n[i] / k >= super::NG))
                        .map(|k| k.to_string())
                        .collect();
                    return input_err(format!(
                        "domain.blocks[{i}] = {}: must divide domain.n[{i}] = {} into blocks of at least {} cells; use one of {}",
                        b[i],
                        d.n[i],
                        super::NG,
                        ok.join(", ")
                    ));
                }
                let bs = d.n[i] / b[i];
                if d.n[i] > 1 && bs < super::NG {
                    return input_err(format!(
                        "domain.blocks[{i}] = {}: blocks of {bs} cells are thinner than the {} ghost cells the scheme needs; use at most {} blocks",
                        b[i],
                        super::NG,
                        d.n[i] / super::NG
                    ));
                }
            }
        }
        let t = &self.time;
        if !(t.t_end.is_finite() && t.t_end > 0.0) {
            return input_err(format!("time.t_end = {}: must be a finite number > 0", t.t_end));
        }
        if !(t.cfl > 0.0 && t.cfl <= 1.0) {
            return input_err(format!("time.cfl = {}: the Courant number must be in (0, 1]", t.cfl));
        }
        if t.max_steps < 1 {
            return input_err("time.max_steps = 0: must be >= 1");
        }
        if !(t.cfl_max >= t.cfl && t.cfl_max <= 1.0) {
            return input_err(format!(
                "time.cfl_max = {}: must be in [time.cfl, 1] = [{}, 1] (the largest Courant number a step may reach)",
                t.cfl_max, t.cfl
            ));
        }
        if t.max_retries > 30 {
            return input_err(format!(
                "time.max_retries = {}: at most 30 (each retry halves dt at least)",
                t.max_retries
            ));
        }
        let o = &self.output;
        if let Some(dt) = o.dt {
            if !(dt.is_finite() && dt > 0.0) {
                return input_err(format!("output.dt = {dt}: must be a finite number > 0"));
            }
        }
        if let Some(e) = o.every {
            if e < 1 {
                return input_err("output.every = 0: must be >= 1 (1 writes every step)");
            }
        }
        if let Some(c) = o.checkpoint_dt {
            if !(c.is_finite() && c > 0.0) {
                return input_err(format!("output.checkpoint_dt = {c}: must be a finite number > 0"));
            }
        }
        if o.dir.as_os_str().is_empty() {
            return input_err("output.dir is empty: give a folder name");
        }
        if let Some(n) = &o.name {
            if n.is_empty() || n.contains('/') || n.contains('\\') || n.starts_with('.') {
                return input_err(format!(
                    "output.name = '{n}': must be a plain file-name stem (no '/', not starting with '.')"
                ));
            }
        }
        for (name, f) in &self.fluids {
            let key = format!("fluids.{name}");
            if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return input_err(format!("[{key}]: fluid names may contain only letters, digits and '_'"));
            }
            match f.kind {
                FluidKind::Adiabatic | FluidKind::Ionized => match f.gamma {
                    Some(g) if g.is_finite() && g > 1.0 => {}
                    Some(g) => return input_err(format!("{key}.gamma = {g}: must be > 1")),
                    None => {
                        return input_err(format!(
                            "{key}.gamma is missing: kind = \"{}\" needs the adiabatic index; add e.g. gamma = 1.4 (or 1.6666666666666667) to [{key}]",
                            format!("{:?}", f.kind).to_lowercase()
                        ))
                    }
                },
                _ => {
                    if f.gamma.is_some() {
                        return input_err(format!(
                            "{key}.gamma is only for kind = \"adiabatic\" or \"ionized\" (this fluid is {:?})",
                            f.kind
                        ));
                    }
                }
            }
            match f.kind {
                FluidKind::Isothermal => match f.sound_speed {
                    Some(c) if c.is_finite() && c > 0.0 => {}
                    Some(c) => return input_err(format!("{key}.sound_speed = {c}: must be > 0")),
                    None => {
                        return input_err(format!(
                            "{key}.sound_speed is missing: kind = \"isothermal\" needs the sound speed; add e.g. sound_speed = 1.0 to [{key}]"
                        ))
                    }
                },
                _ => {
                    if f.sound_speed.is_some() {
                        return input_err(format!("{key}.sound_speed is only for kind = \"isothermal\""));
                    }
                }
            }
            if !(f.density_floor.is_finite() && f.density_floor >= 0.0) {
                return input_err(format!("{key}.density_floor = {}: must be >= 0", f.density_floor));
            }
            if !(f.pressure_floor.is_finite() && f.pressure_floor >= 0.0) {
                return input_err(format!("{key}.pressure_floor = {}: must be >= 0", f.pressure_floor));
            }
            if f.pressure_floor > 0.0 && !f.kind.has_energy() {
                return input_err(format!(
                    "{key}.pressure_floor is only for kind = \"adiabatic\" or \"ionized\""
                ));
            }
            if !(f.freezing_smooth.is_finite() && (0.0..=10.0).contains(&f.freezing_smooth)) {
                return input_err(format!(
                    "{key}.freezing_smooth = {}: must be in [0, 10]",
                    f.freezing_smooth
                ));
            }
        }
        let ionized: Vec<&String> = self
            .fluids
            .iter()
            .filter(|(_, f)| f.kind == FluidKind::Ionized)
            .map(|(n, _)| n)
            .collect();
        match (&self.mhd, ionized.len()) {
            (None, 0) | (Some(_), 1) => {}
            (None, _) => {
                return input_err(format!(
                    "[fluids.{}] is of kind \"ionized\", which needs the magnetic field: add an [mhd] table",
                    ionized[0]
                ))
            }
            (Some(_), 0) => {
                return input_err(
                    "[mhd] needs a fluid of kind = \"ionized\" to carry the field (e.g. [fluids.gas] kind = \"ionized\", gamma = 1.6666666666666667)",
                )
            }
            (Some(_), _) => {
                return input_err(format!(
                    "[mhd]: only one fluid may be of kind \"ionized\" (found {})",
                    ionized.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")
                ))
            }
        }
        if self.mhd.is_some() && self.boundaries().iter().flatten().any(|b| *b == Boundary::Reflecting) {
            return input_err(
                "domain.boundary: reflecting faces are not available with [mhd] in this version; use \"periodic\" or \"outflow\"",
            );
        }
        if self.unsplit_mhd() && self.time.cfl > self.courant_limit() {
            return input_err(format!(
                "time.cfl = {}: with mhd.flux = \"hlld\" in two and three dimensions the ionized fluid takes the unsplit step, stable up to Courant number {}; set time.cfl <= {} (0.4 is usual)",
                self.time.cfl,
                self.courant_limit(),
                self.courant_limit()
            ));
        }
        if self.scheme.flux == GasFlux::Hllc
            && !self
                .fluids
                .values()
                .any(|f| matches!(f.kind, FluidKind::Adiabatic | FluidKind::Isothermal))
        {
            return input_err(
                "scheme.flux = \"hllc\" is the flux of adiabatic and isothermal fluids, and this scene has none (dust always takes the RTVD kernel, the ionized fluid the flux of mhd.flux); remove scheme.flux or add such a fluid",
            );
        }
        if self.fluids.is_empty() && self.particles.is_none() {
            return input_err("no fluid and no particles: add a [fluids.<name>] table (e.g. [fluids.gas] kind = \"adiabatic\") or a [particles] table");
        }
        if let Some(u) = &self.units {
            for (k, v) in [
                ("length_cm", u.length_cm),
                ("mass_g", u.mass_g),
                ("time_s", u.time_s),
                ("mu", u.mu),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return input_err(format!("units.{k} = {v}: must be a finite number > 0"));
                }
            }
        }
        self.validate_shearing_box()?;
        if let Some(t) = self.balance.tolerance {
            if !(t.is_finite() && t >= 0.0) {
                return input_err(format!(
                    "balance.tolerance = {t}: must be a finite number >= 0 (the excess of the slowest rank's work over the mean that moves blocks, e.g. 0.1)"
                ));
            }
        }
        if let Some(p) = &self.particles {
            self.validate_particles(p)?;
        }
        Ok(())
    }

    fn validate_particles(&self, p: &ParticlesCfg) -> Result<(), RunError> {
        let nd = self.domain.n.len();
        let pos = |k: &str, v: Option<f64>| -> Result<f64, RunError> {
            match v {
                Some(x) if x.is_finite() && x > 0.0 => Ok(x),
                Some(x) => input_err(format!("particles.{k} = {x}: must be a finite number > 0")),
                None => input_err(format!("particles.{k} is required for drag = \"{:?}\"", p.drag).to_lowercase()),
            }
        };
        match p.drag {
            DragLaw::None => {
                if p.backreaction {
                    return input_err(
                        "particles.backreaction = true needs a drag law (particles.drag = \"constant\" or \"epstein\")",
                    );
                }
            }
            DragLaw::Constant => {
                pos("stopping_time", p.stopping_time)?;
            }
            DragLaw::Epstein if p.coagulation.mode != CoagMode::MonteCarlo => {
                // Without grain_size each particle's radius follows its own grain mass.
                if p.grain_size.is_some() {
                    pos("grain_size", p.grain_size)?;
                }
                pos("grain_density", p.grain_density)?;
            }
            DragLaw::Epstein => {}
        }
        if p.drag != DragLaw::None {
            let gas = p.gas.as_deref().unwrap_or("gas");
            match self.fluids.get(gas) {
                Some(f) if f.kind != FluidKind::Dust => {}
                Some(_) => {
                    return input_err(format!(
                        "particles.gas = \"{gas}\": the drag needs a gas fluid (adiabatic or isothermal), not dust"
                    ))
                }
                None => {
                    return input_err(format!(
                        "particles.drag needs the gas fluid [fluids.{gas}]; add it or name another with particles.gas"
                    ))
                }
            }
        } else if p.gas.is_some() {
            return input_err("particles.gas is only used with a drag law (particles.drag)");
        }
        if let Some(a) = &p.acceleration {
            if a.len() != nd || !a.iter().all(|x| x.is_finite()) {
                return input_err(format!(
                    "particles.acceleration = {a:?}: give {nd} finite numbers (one per dimension)"
                ));
            }
        }
        if !(p.max_cell_fraction > 0.0 && p.max_cell_fraction <= 1.0) {
            return input_err(format!(
                "particles.max_cell_fraction = {}: must be in (0, 1]",
                p.max_cell_fraction
            ));
        }
        let st = &p.sticking;
        for (key, v) in [("radius", st.radius), ("radius_cells", st.radius_cells)] {
            if let Some(r) = v {
                if !(r.is_finite() && r > 0.0) {
                    return input_err(format!("particles.sticking.{key} = {r}: must be a finite number > 0"));
                }
            }
        }
        if st.radius.is_some() && st.radius_cells.is_some() {
            return input_err(
                "particles.sticking: give either radius (length units) or radius_cells (cells), not both",
            );
        }
        if st.mode == StickingMode::Radius {
            let dx_min = (0..nd)
                .filter(|&d| self.domain.n[d] > 1)
                .map(|d| (self.domain.hi[d] - self.domain.lo[d]) / self.domain.n[d] as f64)
                .fold(f64::INFINITY, f64::min);
            let r = st.radius_in(dx_min);
            for d in (0..nd).filter(|&d| self.domain.n[d] > 1) {
                let l = self.domain.hi[d] - self.domain.lo[d];
                if r >= 0.25 * l {
                    return input_err(format!(
                        "particles.sticking.radius = {r}: must be below a quarter of the domain length {l} along dimension {d}"
                    ));
                }
            }
        }
        self.validate_coagulation(p)
    }

    fn validate_coagulation(&self, p: &ParticlesCfg) -> Result<(), RunError> {
        let co = &p.coagulation;
        let pos = |k: &str, v: Option<f64>| -> Result<(), RunError> {
            match v {
                Some(x) if !(x.is_finite() && x > 0.0) => {
                    input_err(format!("particles.coagulation.{k} = {x}: must be a finite number > 0"))
                }
                _ => Ok(()),
            }
        };
        let physical_keys = [
            ("v_frag", co.v_frag),
            ("alpha", co.alpha),
            ("omega", co.omega),
            ("monomer_mass", co.monomer_mass),
            ("monomer_size", co.monomer_size),
        ];
        if co.mode != CoagMode::MonteCarlo {
            let given: Vec<&str> = [("kernel", co.kernel.map(|_| 0.0)), ("k0", co.k0), ("dm_max", co.dm_max)]
                .into_iter()
                .chain([("material_density", co.material_density)])
                .chain(physical_keys)
                .filter_map(|(k, v)| v.map(|_| k))
                .collect();
            if !given.is_empty() {
                return input_err(format!(
                    "particles.coagulation: {} belong to the Monte Carlo coagulation; set particles.coagulation.mode = \"monte_carlo\" or remove them",
                    given.join(", ")
                ));
            }
            return Ok(());
        }
        if p.sticking.mode != StickingMode::None {
            return input_err(
                "particles.sticking.mode and particles.coagulation.mode = \"monte_carlo\" exclude each other (hit-and-stick merges particles, the Monte Carlo coagulation grows the grains of swarms): keep one of them",
            );
        }
        let Some(kernel) = co.kernel else {
            return input_err(
                "particles.coagulation.kernel: missing; give \"constant\", \"sum\" or \"product\" (K = k0, k0 (m1 + m2), k0 m1 m2) or \"physical\" (K = pi (a1 + a2)^2 dv)",
            );
        };
        pos("material_density", co.material_density)?;
        if let Some(d) = co.dm_max {
            if !(d.is_finite() && d > 0.0 && d <= 1.0) {
                return input_err(format!(
                    "particles.coagulation.dm_max = {d}: must be in (0, 1] (the mass a grain sweeps up in one event, as a fraction of its own)"
                ));
            }
        }
        if p.drag == DragLaw::Epstein {
            for (k, v) in [("grain_size", p.grain_size), ("grain_density", p.grain_density)] {
                if v.is_some() {
                    return input_err(format!(
                        "particles.{k}: with the Monte Carlo coagulation each particle's Epstein stopping time follows its own grain size, from its grain mass and particles.coagulation.material_density; remove particles.{k}"
                    ));
                }
            }
            if co.material_density.is_none() {
                return input_err(
                    "particles.coagulation.material_density: missing; the Epstein drag of growing grains needs it (their radius is (3 m / (4 pi rho_s))^(1/3))",
                );
            }
        }
        if kernel != CoagKernel::Physical {
            match co.k0 {
                Some(k) if k.is_finite() && k > 0.0 => {}
                Some(k) => return input_err(format!("particles.coagulation.k0 = {k}: must be a finite number > 0")),
                None => return input_err("particles.coagulation.k0: missing; give the kernel's coefficient (> 0)"),
            }
            let given: Vec<&str> = physical_keys.iter().filter_map(|(k, v)| v.map(|_| *k)).collect();
            if !given.is_empty() {
                return input_err(format!(
                    "particles.coagulation: {} belong to kernel = \"physical\"; remove them or set particles.coagulation.kernel = \"physical\"",
                    given.join(", ")
                ));
            }
            return Ok(());
        }
        if co.k0.is_some() {
            return input_err(
                "particles.coagulation.k0 is the coefficient of the test kernels; kernel = \"physical\" takes none: remove it",
            );
        }
        if self.units.is_none() {
            return input_err(
                "particles.coagulation.kernel = \"physical\" needs the code's units: add [units] with length_cm, mass_g, time_s (and mu) for the Brownian motion's k_B T and the gas viscosity",
            );
        }
        if p.drag != DragLaw::Epstein {
            return input_err(
                "particles.coagulation.kernel = \"physical\" needs particles.drag = \"epstein\" (each grain's stopping time from its size)",
            );
        }
        pos("v_frag", co.v_frag)?;
        pos("omega", co.omega)?;
        pos("monomer_mass", co.monomer_mass)?;
        pos("monomer_size", co.monomer_size)?;
        match co.alpha {
            Some(a) if !(a.is_finite() && a >= 0.0) => {
                return input_err(format!("particles.coagulation.alpha = {a}: must be a finite number >= 0"))
            }
            Some(a) if a > 0.0 && co.omega.is_none() => {
                return input_err(
                    "particles.coagulation.omega: missing; the turbulence (alpha > 0) needs the orbital frequency, whose inverse is the turnover time of the largest eddies",
                )
            }
            _ => {}
        }
        if co.monomer_mass.is_some() && co.monomer_size.is_some() {
            return input_err("particles.coagulation: give monomer_mass or monomer_size, not both");
        }
        if co.v_frag.is_some() && co.monomer().is_none() {
            return input_err(
                "particles.coagulation.monomer_mass (or monomer_size): missing; fragmentation (v_frag) needs the smallest fragment",
            );
        }
        if !(co.erosion_mass_ratio.is_finite() && co.erosion_mass_ratio > 1.0) {
            return input_err(format!(
                "particles.coagulation.erosion_mass_ratio = {}: must be a finite number > 1",
                co.erosion_mass_ratio
            ));
        }
        Ok(())
    }
}
