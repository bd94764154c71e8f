//! Error against main-loop time from the speed-against-error table of `piernik-study`.

use super::*;

/// One row of the speed-against-error table (`piernik-study`).
#[derive(Debug, Clone)]
pub struct SpeedRow {
    pub case: String,
    pub limiter: String,
    pub cfl: f64,
    pub n: usize,
    pub time_s: f64,
    pub l1: f64,
}

/// Reads the CSV of `piernik-study` (header `case,limiter,cfl,n,steps,time_s,l1`).
pub fn read_speed_csv(path: &Path) -> Result<Vec<SpeedRow>, PlotError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| PlotError::Input(format!("cannot read '{}': {e}", path.display())))?;
    let mut lines = text.lines();
    let header = lines.next().unwrap_or("");
    if header.trim() != "case,limiter,cfl,n,steps,time_s,l1" {
        return Err(PlotError::Input(format!(
            "'{}': not a piernik-study table (header '{header}')",
            path.display()
        )));
    }
    let mut rows = vec![];
    for (k, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let f: Vec<&str> = line.split(',').collect();
        let bad = || PlotError::Input(format!("'{}' line {}: cannot read '{line}'", path.display(), k + 2));
        if f.len() != 7 {
            return Err(bad());
        }
        rows.push(SpeedRow {
            case: f[0].to_string(),
            limiter: f[1].to_string(),
            cfl: f[2].parse().map_err(|_| bad())?,
            n: f[3].parse().map_err(|_| bad())?,
            time_s: f[5].parse().map_err(|_| bad())?,
            l1: f[6].parse().map_err(|_| bad())?,
        });
    }
    Ok(rows)
}

/// Athena++ (VL2, PLM, HLLC, CFL 0.8) on Sod (gamma 1.4, t = 0.25, [-0.5, 0.5]), measured on a
/// machine of this kind: (N, main-loop seconds, L1 of the density).
pub const ATHENA_SOD: [(usize, f64, f64); 4] = [
    (128, 3.1e-3, 3.46e-3),
    (256, 10.2e-3, 1.83e-3),
    (512, 31.9e-3, 1.05e-3),
    (1024, 132e-3, 5.51e-4),
];

/// Error against main-loop time, log-log, of the rows of one `case`: one line per limiter
/// and CFL number through the resolutions (labelled by N at the ends), and for Sod the
/// Athena++ reference points.
pub fn speed(rows: &[SpeedRow], case: &str, out: &Path, size: (u32, u32)) -> Result<(), PlotError> {
    let mine: Vec<&SpeedRow> = rows
        .iter()
        .filter(|r| r.case == case && r.l1 > 0.0 && r.time_s > 0.0)
        .collect();
    if mine.is_empty() {
        return Err(PlotError::Input(format!("no rows of case '{case}' in the table")));
    }
    let mut keys: Vec<(String, f64)> = vec![];
    for r in &mine {
        if !keys.iter().any(|(l, c)| *l == r.limiter && *c == r.cfl) {
            keys.push((r.limiter.clone(), r.cfl));
        }
    }
    let nk = keys.len() + usize::from(case == "sod");
    let mut series = vec![];
    for (i, (lim, cfl)) in keys.iter().enumerate() {
        let mut pts: Vec<(usize, f64, f64)> = mine
            .iter()
            .filter(|r| r.limiter == *lim && r.cfl == *cfl)
            .map(|r| (r.n, r.time_s, r.l1))
            .collect();
        pts.sort_by_key(|p| p.0);
        let (n0, n1) = (pts.first().unwrap().0, pts.last().unwrap().0);
        series.push(Series {
            label: Some(format!("{lim}, CFL {cfl} (N {n0}..{n1})")),
            colour: series_colour(i, nk),
            mark: Mark::LineDots,
            dot: 3,
            pts: pts.iter().map(|p| (p.1, p.2)).collect(),
        });
    }
    if case == "sod" {
        series.push(Series {
            label: Some("Athena++ VL2/PLM/HLLC (N 128..1024)".into()),
            colour: BLACK,
            mark: Mark::LineDots,
            dot: 5,
            pts: ATHENA_SOD.iter().map(|p| (p.1, p.2)).collect(),
        });
    }
    let c = XyChart {
        title: format!("{case}: L1 error against main-loop time"),
        x_desc: "main-loop time [s]".into(),
        y_desc: "L1 error".into(),
        log_x: true,
        log_y: true,
        series,
        legend: true,
        note: None,
    };
    save_xy(out, size, &c, None)
}
