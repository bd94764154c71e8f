//! Line figures of 1D outputs: velocity against position (grid and particles) and profiles
//! of a field through time.

use super::*;

/// Velocity against position (the seed paper's Fig. 1): per file, grid `field` against the
/// cell centres as a line (when the file has the field) and the particles' matching velocity
/// component against their position as dots (when it has particles). Needs 1D outputs.
pub fn velocity(outputs: &[Output], field: &str, out: &Path, size: (u32, u32)) -> Result<(), PlotError> {
    let n = outputs.len();
    let mut series = Vec::new();
    let mut axis = None;
    let mut units = None;
    let vcomp = particle_velocity_of(field);
    let (mut any_field, mut any_part) = (false, false);
    for (i, o) in outputs.iter().enumerate() {
        let d = axis_1d(o, "velocity")?;
        axis.get_or_insert(d);
        let colour = series_colour(i, n);
        let has_field = o.has_field(field);
        let has_part = o.has_particles();
        if !has_field && !has_part {
            // Names the fields the file has.
            o.field(field)?;
        }
        let label = format!("t = {} ({})", fmt_num(o.time), o.file_name());
        if has_field {
            any_field = true;
            units = units.or_else(|| o.field_units(field));
            let v = o.field(field)?;
            let xs = o.centres(d);
            // A 1D field along any axis is a flat array in the order of that axis.
            series.push(Series {
                label: Some(label.clone()),
                colour,
                mark: Mark::Line,
                dot: 2,
                pts: xs.into_iter().zip(v).collect(),
            });
        }
        if has_part {
            any_part = true;
            let p = o.particles()?;
            series.push(Series {
                label: Some(if has_field {
                    format!("{label}, particles")
                } else {
                    label
                }),
                colour,
                mark: Mark::Dots,
                dot: 2,
                pts: p.x[d].iter().copied().zip(p.v[vcomp].iter().copied()).collect(),
            });
        }
    }
    let d = axis.unwrap_or(0);
    let what = match (any_field, any_part) {
        (true, true) => format!("{field} (lines), particle v{} (dots)", AXES[vcomp]),
        (true, false) => field.to_string(),
        _ => format!("particle v{}", AXES[vcomp]),
    };
    let y_name = match (any_field, any_part) {
        (true, false) => field.to_string(),
        (false, true) => format!("v{}", AXES[vcomp]),
        _ => format!("{field}, v{}", AXES[vcomp]),
    };
    let refs: Vec<&Output> = outputs.iter().collect();
    let c = XyChart {
        title: format!("{}: {what}, {}", problems(&refs), time_span(outputs)),
        x_desc: with_units(AXES[d], Some(LENGTH_UNIT)),
        y_desc: with_units(&y_name, Some(units.as_deref().unwrap_or(VELOCITY_UNIT))),
        log_x: false,
        log_y: false,
        series,
        legend: true,
        note: None,
    };
    let xr = outputs.first().map(|o| o.lo[d]..o.hi[d]);
    save_xy(out, size, &c, xr)
}

/// Profile evolution of a 1D run (the seed paper's Fig. 2): grid `field` against the cell
/// centres, one line per file, optionally on a log axis. Needs 1D outputs with the field.
pub fn profiles(outputs: &[Output], field: &str, log: bool, out: &Path, size: (u32, u32)) -> Result<(), PlotError> {
    let n = outputs.len();
    let mut series = Vec::new();
    let mut axis = 0;
    let mut units = None;
    for (i, o) in outputs.iter().enumerate() {
        let d = axis_1d(o, "profiles")?;
        if i == 0 {
            axis = d;
        }
        let v = o.field(field)?;
        units = units.or_else(|| o.field_units(field));
        if log && v.iter().all(|&x| x <= 0.0) {
            return Err(PlotError::Input(format!(
                "{}: {field} has no positive values for a log axis",
                o.path.display()
            )));
        }
        series.push(Series {
            label: Some(format!("t = {}", fmt_num(o.time))),
            colour: series_colour(i, n),
            mark: Mark::Line,
            dot: 2,
            pts: o.centres(d).into_iter().zip(v).collect(),
        });
    }
    let refs: Vec<&Output> = outputs.iter().collect();
    let c = XyChart {
        title: format!("{}: {field}, {}", problems(&refs), time_span(outputs)),
        x_desc: with_units(AXES[axis], Some(LENGTH_UNIT)),
        y_desc: with_units(field, units.as_deref()),
        log_x: false,
        log_y: log,
        series,
        legend: true,
        note: None,
    };
    let xr = outputs.first().map(|o| o.lo[axis]..o.hi[axis]);
    save_xy(out, size, &c, xr)
}
