//! Particle figures: positions with aggregates marked, and the aggregates' statistics.

use super::map_2d::{mesh_2d, square_builder, MAP_MARGIN, MAP_XLABEL};
use super::*;

/// Dot radius in pixels of a particle of `m` monomers: area grows with the monomer count.
pub fn dot_radius(m: u64, r1: f64) -> u32 {
    (r1 * (m.max(1) as f64).sqrt()).round().clamp(1.0, 40.0) as u32
}

/// Particle positions with aggregates marked (the seed paper's Fig. 4): x–y for 2D outputs,
/// x against vx for 1D ones; dot area grows with the monomer count, colour by monomers.
pub fn particles(o: &Output, out: &Path, size: (u32, u32)) -> Result<(), PlotError> {
    let act = o.active_axes();
    if act.len() > 2 || o.ndim > 2 {
        return Err(PlotError::Input(format!(
            "particles needs a 1D or 2D output; {} is {}D",
            o.path.display(),
            act.len().max(o.ndim)
        )));
    }
    let p = o.particles()?;
    let aggs = p.monomers.iter().filter(|&&m| m > 1).count();
    let largest = p.monomers.iter().copied().max().unwrap_or(0);
    let title = format!(
        "{} t = {}: {} particles, {} aggregates, largest {} monomers",
        o.problem,
        fmt_num(o.time),
        p.len(),
        aggs,
        largest
    );
    let two_d = act.len() == 2;
    let (ax, ay) = if two_d {
        (act[0], act[1])
    } else {
        (act.first().copied().unwrap_or(0), 0)
    };
    let xs = &p.x[ax];
    let ys = if two_d { &p.x[ay] } else { &p.v[ax] };
    let xr = o.lo[ax]..o.hi[ax];
    let yr = if two_d {
        o.lo[ay]..o.hi[ay]
    } else {
        let (a, b) = min_max(ys.iter().copied());
        padded(a, b)
    };
    // Larger ones drawn last, on top.
    let mut order: Vec<usize> = (0..p.len()).collect();
    order.sort_by_key(|&i| p.monomers[i]);
    let lmax = (largest.max(2) as f64).log10();
    let colour = |m: u64| {
        if largest <= 1 {
            PALETTE[0]
        } else {
            viridis((m.max(1) as f64).log10() / lmax)
        }
    };
    let r1 = if p.len() > 20000 { 1.0 } else { 2.0 };

    check_out_path(out)?;
    let root = BitMapBackend::new(out, size).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let cb_w = if largest > 1 { 95.min(size.0 / 6) } else { 0 };
    let (main, bar) = root.split_horizontally(size.0 - cb_w);
    let mut b = if two_d {
        square_builder(&main, &title, &xr, &yr)
    } else {
        let mut b = ChartBuilder::on(&main);
        b.caption(&title, (FONT, CAPTION_PX - 2))
            .margin(MAP_MARGIN)
            .x_label_area_size(MAP_XLABEL)
            .y_label_area_size(75);
        b
    };
    let yr_span = yr.end - yr.start;
    let mut chart = b.build_cartesian_2d(xr, yr).map_err(draw_err)?;
    if two_d {
        mesh_2d(&mut chart, (ax, ay))?;
    } else {
        let fy = snapped_tick(yr_span);
        chart
            .configure_mesh()
            .x_desc(with_units(AXES[ax], Some(LENGTH_UNIT)))
            .y_desc(with_units(&format!("v{}", AXES[ax]), Some(VELOCITY_UNIT)))
            .axis_desc_style((FONT, LABEL_PX))
            .label_style((FONT, TICK_PX))
            .x_label_formatter(&tick)
            .y_label_formatter(&fy)
            .light_line_style(RGBColor(235, 235, 235))
            .bold_line_style(RGBColor(215, 215, 215))
            .draw()
            .map_err(draw_err)?;
    }
    chart
        .draw_series(order.iter().map(|&i| {
            let m = p.monomers[i];
            Circle::new((xs[i], ys[i]), dot_radius(m, r1), colour(m).filled())
        }))
        .map_err(draw_err)?;
    if largest > 1 {
        let (_, h) = main.dim_in_pixel();
        let (_, ph) = chart.plotting_area().dim_in_pixel();
        let (_, py) = chart.plotting_area().get_base_pixel();
        let bottom = (h as i32 - py - ph as i32).max(0) as u32;
        monomer_bar(&bar, largest, py.max(0) as u32, bottom)?;
    }
    root.present().map_err(draw_err)
}

/// The colour bar of monomer counts (log axis, 1 to `largest`).
fn monomer_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    largest: u64,
    top: u32,
    bottom: u32,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    // A linear axis of log2(monomers), labelled at powers of two.
    let hi = (largest.max(2) as f64).log2();
    let mut chart = ChartBuilder::on(area)
        .margin_top(top)
        .margin_bottom(bottom)
        .margin_right(8)
        .margin_left(4)
        .y_label_area_size(0)
        .right_y_label_area_size(55)
        .build_cartesian_2d(0.0..1.0, 0.0..hi)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(0)
        .y_desc("monomers")
        .axis_desc_style((FONT, TICK_PX))
        .draw()
        .map_err(draw_err)?;
    let steps = 128;
    chart
        .draw_series((0..steps).map(|k| {
            let a = hi * k as f64 / steps as f64;
            let b = hi * (k + 1) as f64 / steps as f64;
            Rectangle::new([(0.0, a), (1.0, b)], viridis((k as f64 + 0.5) / steps as f64).filled())
        }))
        .map_err(draw_err)?;
    let nticks = hi.floor() as usize + 1;
    let every = nticks.div_ceil(8).max(1);
    let style = (FONT, TICK_PX - 1)
        .into_font()
        .color(&BLACK)
        .pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Left,
            plotters::style::text_anchor::VPos::Center,
        ));
    for k in (0..nticks).step_by(every) {
        let y = k as f64;
        // Backend pixels, made relative to the bar's area.
        let (px, py) = chart.backend_coord(&(1.0, y));
        let (bx, by) = area.get_base_pixel();
        let (px, py) = (px - bx, py - by);
        area.draw(&PathElement::new(vec![(px - 4, py), (px + 3, py)], BLACK))
            .map_err(draw_err)?;
        area.draw(&Text::new(format!("{}", 1u64 << k), (px + 6, py), style.clone()))
            .map_err(draw_err)?;
    }
    Ok(())
}

/// One file of the `aggregates` series: the output, its statistics and its particles.
pub struct AggregateFile<'a> {
    /// The output.
    pub output: &'a Output,
    /// Its statistics.
    pub stats: &'a AggregateStats,
    /// Its particles.
    pub particles: &'a ParticleSet,
}

/// Aggregate figures of a time series: left, the counts per power-of-two monomer bin against
/// time (one line per bin); right, gyration radius against monomers (log–log) of the last
/// file, with the fitted N = k Rg^D.
pub fn aggregates(files: &[AggregateFile], out: &Path, size: (u32, u32)) -> Result<(), PlotError> {
    let nbins = files.iter().map(|f| f.stats.bins.len()).max().unwrap_or(0);
    let series: Vec<Series> = (0..nbins)
        .map(|k| Series {
            label: Some(format!("{} monomer{}", bin_label(k), if k == 0 { "" } else { "s" })),
            colour: series_colour(k, nbins),
            mark: Mark::LineDots,
            dot: 3,
            pts: files
                .iter()
                .map(|f| (f.output.time, f.stats.bins.get(k).copied().unwrap_or(0) as f64))
                .collect(),
        })
        .collect();
    let outs: Vec<&Output> = files.iter().map(|f| f.output).collect();
    let (t0, t1) = min_max(outs.iter().map(|o| o.time));
    let left = XyChart {
        title: format!(
            "{}: mass distribution, t = {} .. {}",
            problems(&outs),
            fmt_num(t0),
            fmt_num(t1)
        ),
        x_desc: "t [code_time]".into(),
        y_desc: "particles per bin".into(),
        log_x: false,
        log_y: true,
        series,
        legend: true,
        note: None,
    };

    let last = files.last().ok_or_else(|| PlotError::Input("no files".into()))?;
    let mut right_series = Vec::new();
    let mut note = None;
    let mut fit_txt = String::new();
    match &last.particles.gyration_radius {
        None => note = Some("no gyration_radius in this file".to_string()),
        Some(rg) => {
            let m = &last.particles.monomers;
            let (mut fitted, mut small) = (Vec::new(), Vec::new());
            for (&n, &r) in m.iter().zip(rg) {
                if n > 1 && r > 0.0 {
                    if n >= FRACTAL_MIN_MONOMERS {
                        fitted.push((n as f64, r));
                    } else {
                        small.push((n as f64, r));
                    }
                }
            }
            if fitted.is_empty() && small.is_empty() {
                note = Some("no aggregates".to_string());
            }
            right_series.push(Series {
                label: Some(format!("aggregates (>= {FRACTAL_MIN_MONOMERS} monomers)")),
                colour: PALETTE[0],
                mark: Mark::Dots,
                dot: 3,
                pts: fitted.clone(),
            });
            if !small.is_empty() {
                right_series.push(Series {
                    label: Some("2 monomers (not fitted)".into()),
                    colour: PALETTE[7],
                    mark: Mark::Dots,
                    dot: 3,
                    pts: small,
                });
            }
            if let Some(Some(fit)) = last.stats.fractal {
                let (n0, n1) = min_max(fitted.iter().map(|p| p.0));
                let pts = (0..=40)
                    .map(|k| {
                        let n = n0 * (n1 / n0).powf(k as f64 / 40.0);
                        (n, ((n.ln() - fit.intercept) / fit.slope).exp())
                    })
                    .collect();
                fit_txt = format!(", D = {:.3} ({} aggregates)", fit.slope, fit.n);
                right_series.push(Series {
                    label: Some(format!("fit N = k Rg^D, D = {:.3}", fit.slope)),
                    colour: PALETTE[3],
                    mark: Mark::Line,
                    dot: 2,
                    pts,
                });
            } else if note.is_none() {
                fit_txt = ", too few aggregates for a fit".into();
            }
        }
    }
    let right = XyChart {
        title: format!("t = {}{fit_txt}", fmt_num(last.output.time)),
        x_desc: "monomers".into(),
        y_desc: with_units("gyration radius", Some(LENGTH_UNIT)),
        log_x: true,
        log_y: true,
        series: right_series,
        legend: true,
        note,
    };

    check_out_path(out)?;
    let root = BitMapBackend::new(out, size).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let (l, r) = root.split_horizontally(size.0 / 2);
    draw_xy(&l, &left, None)?;
    draw_xy(&r, &right, None)?;
    root.present().map_err(draw_err)
}
