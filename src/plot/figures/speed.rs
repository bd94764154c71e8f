//! Error against main-loop time from the speed-against-error table of `piernik-study`.

use super::*;

/// One row of the speed-against-error table (`piernik-study`).
#[derive(Debug, Clone)]
pub struct SpeedRow {
    pub case: String,
    /// The gas sweeps' flux (`rtvd` in tables without the column).
    pub flux: String,
    pub limiter: String,
    pub cfl: f64,
    pub n: usize,
    pub time_s: f64,
    /// Whole-process wall time (tables without the column: none).
    pub wall_s: Option<f64>,
    pub l1: f64,
}

impl SpeedRow {
    /// The setting of the row: the limiter, after the flux when it is not RTVD.
    pub fn setting(&self) -> String {
        if self.flux == "rtvd" {
            self.limiter.clone()
        } else {
            format!("{}-{}", self.flux, self.limiter)
        }
    }
}

/// The header of the table `piernik-study` writes.
pub const SPEED_HEADER: &str = "case,flux,limiter,cfl,n,steps,time_s,wall_s,l1";
/// The header of its tables before the flux and whole-process columns.
const SPEED_HEADER_RTVD: &str = "case,limiter,cfl,n,steps,time_s,l1";

/// Reads the CSV of `piernik-study` (header [`SPEED_HEADER`], or the older one without the
/// `flux` and `wall_s` columns).
pub fn read_speed_csv(path: &Path) -> Result<Vec<SpeedRow>, PlotError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| PlotError::Input(format!("cannot read '{}': {e}", path.display())))?;
    let mut lines = text.lines();
    let header = lines.next().unwrap_or("");
    let full = header.trim() == SPEED_HEADER;
    if !full && header.trim() != SPEED_HEADER_RTVD {
        return Err(PlotError::Input(format!(
            "'{}': not a piernik-study table (header '{header}')",
            path.display()
        )));
    }
    let mut rows = vec![];
    for (k, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let f: Vec<&str> = line.split(',').collect();
        let bad = || PlotError::Input(format!("'{}' line {}: cannot read '{line}'", path.display(), k + 2));
        if f.len() != if full { 9 } else { 7 } {
            return Err(bad());
        }
        // Without the flux column, the fields from the limiter on sit one to the left.
        let o = usize::from(full);
        let wall_s: Option<f64> = if full {
            Some(f[7].parse().map_err(|_| bad())?).filter(|w: &f64| w.is_finite())
        } else {
            None
        };
        rows.push(SpeedRow {
            case: f[0].to_string(),
            flux: if full { f[1].to_string() } else { "rtvd".to_string() },
            limiter: f[1 + o].to_string(),
            cfl: f[2 + o].parse().map_err(|_| bad())?,
            n: f[3 + o].parse().map_err(|_| bad())?,
            time_s: f[5 + o].parse().map_err(|_| bad())?,
            wall_s,
            l1: f[6 + 2 * o].parse().map_err(|_| bad())?,
        });
    }
    Ok(rows)
}

/// Another code's ladder on the same case, measured side by side with this code's (a table
/// such as `docs/peers/athena_sod.csv`, written by `ci/peer-athena-sod`).
#[derive(Debug, Clone)]
pub struct Peer {
    /// What the points are (the table's `# label:` line, or else its file name).
    pub label: String,
    /// The case of `piernik-study` they are measured on (the `# case:` line; `sod` without
    /// one).
    pub case: String,
    /// (N, main-loop seconds, L1 error) per resolution.
    pub points: Vec<(usize, f64, f64)>,
    /// Whole-process wall seconds per resolution (in the order of `points`).
    pub wall: Vec<f64>,
}

/// Reads a peer table: `#` comment lines (one of them may be `# label: TEXT`), then the header
/// `n,main_loop_s,wall_s,l1` and one row per resolution.
pub fn read_peer_csv(path: &Path) -> Result<Peer, PlotError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| PlotError::Input(format!("cannot read '{}': {e}", path.display())))?;
    let mut label = path
        .file_stem()
        .map_or(String::new(), |s| s.to_string_lossy().to_string());
    let mut points = vec![];
    let mut wall = vec![];
    let mut case = "sod".to_string();
    let mut header = false;
    for (k, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let bad = || PlotError::Input(format!("'{}' line {}: cannot read '{line}'", path.display(), k + 1));
        if let Some(c) = line.strip_prefix('#') {
            if let Some(l) = c.trim().strip_prefix("label:") {
                label = l.trim().to_string();
            }
            if let Some(l) = c.trim().strip_prefix("case:") {
                case = l.trim().to_string();
            }
        } else if !header {
            if line.trim() != "n,main_loop_s,wall_s,l1" {
                return Err(PlotError::Input(format!(
                    "'{}': not a peer table (header '{line}', expected 'n,main_loop_s,wall_s,l1')",
                    path.display()
                )));
            }
            header = true;
        } else {
            let f: Vec<&str> = line.split(',').collect();
            if f.len() != 4 {
                return Err(bad());
            }
            points.push((
                f[0].parse().map_err(|_| bad())?,
                f[1].parse().map_err(|_| bad())?,
                f[3].parse().map_err(|_| bad())?,
            ));
            wall.push(f[2].parse().map_err(|_| bad())?);
        }
    }
    if points.is_empty() {
        return Err(PlotError::Input(format!("'{}': no rows", path.display())));
    }
    Ok(Peer {
        label,
        case,
        points,
        wall,
    })
}

/// Error against main-loop time (or, `whole`, the whole process's wall time), log-log, of
/// the rows of one `case`: one line per setting (flux and limiter) and CFL number through the
/// resolutions (labelled by N at the ends), and the points of a `peer` measured on the same
/// case, if given.
pub fn speed(
    rows: &[SpeedRow],
    case: &str,
    peer: Option<&Peer>,
    whole: bool,
    out: &Path,
    size: (u32, u32),
) -> Result<(), PlotError> {
    let time = |r: &SpeedRow| if whole { r.wall_s.unwrap_or(f64::NAN) } else { r.time_s };
    let mine: Vec<&SpeedRow> = rows
        .iter()
        .filter(|r| r.case == case && r.l1 > 0.0 && time(r) > 0.0)
        .collect();
    if mine.is_empty() {
        return Err(PlotError::Input(format!(
            "no rows of case '{case}' in the table{}",
            if whole { " with a whole-process time" } else { "" }
        )));
    }
    let mut keys: Vec<(String, f64)> = vec![];
    for r in &mine {
        if !keys.iter().any(|(l, c)| *l == r.setting() && *c == r.cfl) {
            keys.push((r.setting(), r.cfl));
        }
    }
    let nk = keys.len() + usize::from(peer.is_some());
    let mut series = vec![];
    for (i, (lim, cfl)) in keys.iter().enumerate() {
        let mut pts: Vec<(usize, f64, f64)> = mine
            .iter()
            .filter(|r| r.setting() == *lim && r.cfl == *cfl)
            .map(|r| (r.n, time(r), r.l1))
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
    if let Some(p) = peer {
        let (n0, n1) = (p.points.iter().map(|q| q.0).min(), p.points.iter().map(|q| q.0).max());
        series.push(Series {
            label: Some(format!("{} (N {}..{})", p.label, n0.unwrap_or(0), n1.unwrap_or(0))),
            colour: BLACK,
            mark: Mark::LineDots,
            dot: 5,
            pts: p
                .points
                .iter()
                .zip(&p.wall)
                .map(|(q, w)| (if whole { *w } else { q.1 }, q.2))
                .collect(),
        });
    }
    let c = XyChart {
        title: format!(
            "{case}: L1 error against {}",
            if whole { "whole-process time" } else { "main-loop time" }
        ),
        x_desc: if whole {
            "whole-process wall time [s]"
        } else {
            "main-loop time [s]"
        }
        .into(),
        y_desc: "L1 error".into(),
        log_x: true,
        log_y: true,
        series,
        legend: true,
        note: None,
    };
    save_xy(out, size, &c, None)
}
