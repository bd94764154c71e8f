//! Decomposition independence to the last bit: every shipped problem, run on 1, 2, 3 and 4
//! ranks and cut into different block layouts, writes the same field data, bit for bit, in
//! every numbered output. Covers periodic, outflow and reflecting faces (also mixed, one kind
//! per face), block counts that do not divide evenly among ranks, blocks only NG cells thick,
//! and 2-D runs of over a hundred steps (the sweep order alternates every step).

mod common;
use common::*;
use std::time::Instant;

/// One run of a matrix: number of ranks and `domain.blocks`.
type Layout = (usize, &'static str);

/// 1-D layouts on 64 cells (blocks of 64 down to 4 cells; 3 ranks own 2, 1 and 1 blocks).
const L1D: &[Layout] = &[
    (1, "[1]"),
    (1, "[4]"),
    (2, "[2]"),
    (2, "[8]"),
    (3, "[4]"),
    (4, "[4]"),
    (4, "[16]"),
];

/// 2-D layouts (on 32^2 the [8,8] blocks are 4 cells wide; 8 blocks on 3 ranks split rows).
const L2D: &[Layout] = &[
    (1, "[1,1]"),
    (1, "[2,2]"),
    (2, "[2,1]"),
    (2, "[1,2]"),
    (2, "[4,2]"),
    (3, "[4,2]"),
    (4, "[2,2]"),
    (4, "[4,2]"),
    (4, "[8,8]"),
];

/// 3-D layouts.
const L3D: &[Layout] = &[
    (1, "[1,1,1]"),
    (1, "[2,2,2]"),
    (2, "[2,1,1]"),
    (2, "[1,2,2]"),
    (3, "[2,2,2]"),
    (4, "[2,2,2]"),
    (4, "[1,1,4]"),
];

fn block_count(blocks: &str) -> u64 {
    blocks
        .trim_matches(|c| c == '[' || c == ']')
        .split(',')
        .map(|s| s.trim().parse::<u64>().unwrap())
        .product()
}

/// Runs `problem` with `sets` in every layout and asserts that each numbered output of each
/// run equals the one of the first layout to the last bit (same files, same times, same
/// fields), and that all runs took the same number of steps.
fn matrix(label: &str, problem_name: &str, sets: &[&str], layouts: &[Layout]) {
    let t0 = Instant::now();
    let file = problem(problem_name);
    let run = |(ranks, blocks): Layout| {
        let dir = tmp();
        let b = format!("domain.blocks={blocks}");
        let mut s = sets.to_vec();
        s.push(&b);
        run_ok(ranks, &file, &s, dir.path());
        let sm = summary(dir.path());
        assert_eq!(sm["ranks"].as_u64(), Some(ranks as u64), "{label}: ranks in summary");
        assert_eq!(
            sm["blocks"].as_u64(),
            Some(block_count(blocks)),
            "{label}: blocks in summary"
        );
        (dir, sm)
    };
    let (r0, b0) = layouts[0];
    let (ref_dir, ref_sum) = run(layouts[0]);
    let ref_files = numbered_outputs(ref_dir.path(), problem_name);
    assert!(ref_files.len() >= 2, "{label}: only {} outputs", ref_files.len());
    let names = |v: &[std::path::PathBuf]| -> Vec<String> {
        v.iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect()
    };
    for &(ranks, blocks) in &layouts[1..] {
        let (dir, sm) = run((ranks, blocks));
        let what = format!("{label}: {ranks} ranks, blocks {blocks} vs {r0} rank, blocks {b0}");
        let files = numbered_outputs(dir.path(), problem_name);
        assert_eq!(names(&files), names(&ref_files), "{what}: output files differ");
        assert_eq!(sm["steps"], ref_sum["steps"], "{what}: step counts differ");
        for (a, b) in ref_files.iter().zip(&files) {
            let wf = format!("{what}, {}", a.file_name().unwrap().to_string_lossy());
            assert_eq!(time_of(a).to_bits(), time_of(b).to_bits(), "{wf}: current_time differs");
            assert_bitwise(a, b, &wf);
        }
    }
    println!(
        "{label}: {} layouts, {} outputs each, {} steps: identical to the last bit ({:.1} s)",
        layouts.len(),
        ref_files.len(),
        ref_sum["steps"],
        t0.elapsed().as_secs_f64()
    );
}

#[test]
fn sod_outflow() {
    matrix("sod outflow", "sod", &["domain.n=[64]", "output.dt=0.05"], L1D);
}

#[test]
fn sod_reflecting_ends() {
    // Rarefaction reflected at the low wall (reaches it at t ~ 0.42), shock leaving through the
    // high face; then the shock reflected at the high wall (reaches it at t ~ 0.29).
    matrix(
        "sod reflecting|outflow",
        "sod",
        &[
            "domain.n=[64]",
            "time.t_end=0.6",
            "output.dt=0.1",
            r#"domain.boundary=[["reflecting","outflow"]]"#,
        ],
        L1D,
    );
    matrix(
        "sod outflow|reflecting",
        "sod",
        &[
            "domain.n=[64]",
            "time.t_end=0.6",
            "output.dt=0.1",
            r#"domain.boundary=[["outflow","reflecting"]]"#,
        ],
        L1D,
    );
}

#[test]
fn sound_wave_periodic() {
    matrix(
        "sound_wave adiabatic",
        "sound_wave",
        &["domain.n=[64]", "output.dt=0.25"],
        L1D,
    );
    matrix(
        "sound_wave isothermal",
        "sound_wave",
        &[
            "domain.n=[64]",
            "output.dt=0.25",
            r#"fluids.gas={kind="isothermal",sound_speed=1.0}"#,
        ],
        L1D,
    );
}

#[test]
fn dust_sine_periodic() {
    // Shock at t_s = 0.159, run to 3 t_s with 12 outputs.
    matrix("dust_sine", "dust_sine", &["domain.n=[64]"], L1D);
}

#[test]
fn dust_fronts_periodic_2d() {
    // 111 steps, sweeps x-y and y-x alternating; fronts cross block and rank faces, merge.
    matrix(
        "dust_fronts 64^2",
        "dust_fronts",
        &["domain.n=[64,64]", "output.dt=0.1"],
        L2D,
    );
}

const SEDOV_2D: [&str; 3] = ["domain.n=[32,32]", "domain.lo=[-0.5,-0.5]", "domain.hi=[0.5,0.5]"];

fn with<'a>(base: &[&'a str], more: &[&'a str]) -> Vec<&'a str> {
    base.iter().chain(more).copied().collect()
}

#[test]
fn sedov_2d_outflow() {
    matrix(
        "sedov 2-D outflow",
        "sedov",
        &with(
            &SEDOV_2D,
            &[
                r#"domain.boundary=["outflow","outflow"]"#,
                "time.t_end=0.1",
                "output.dt=0.025",
            ],
        ),
        L2D,
    );
}

#[test]
fn sedov_2d_reflecting_many_steps() {
    // The blast reflects off the walls; CFL 0.4 gives over a hundred steps, output every 30 steps.
    matrix(
        "sedov 2-D reflecting",
        "sedov",
        &with(
            &SEDOV_2D,
            &[
                r#"domain.boundary=["reflecting","reflecting"]"#,
                "time.t_end=0.4",
                "time.cfl=0.4",
                "output.every=30",
            ],
        ),
        L2D,
    );
}

#[test]
fn sedov_2d_mixed_faces() {
    // x periodic, y reflecting at the bottom and outflow at the top: no symmetry left to hide
    // a face filled from the wrong side.
    matrix(
        "sedov 2-D periodic x, reflecting|outflow y",
        "sedov",
        &with(
            &SEDOV_2D,
            &[
                r#"domain.boundary=["periodic",["reflecting","outflow"]]"#,
                "time.t_end=0.3",
                "output.dt=0.05",
            ],
        ),
        L2D,
    );
}

#[test]
fn sedov_3d_outflow() {
    matrix(
        "sedov 3-D 16^3 outflow",
        "sedov",
        &["domain.n=[16,16,16]", "output.dt=0.0125"],
        L3D,
    );
}

#[test]
fn sedov_3d_reflecting() {
    // 24^3: single blocks hold 1.5 pencil tiles along x; the blast reaches the walls.
    matrix(
        "sedov 3-D 24^3 reflecting",
        "sedov",
        &[
            "domain.n=[24,24,24]",
            r#"domain.boundary=["reflecting","reflecting","reflecting"]"#,
            "time.t_end=0.15",
            "output.dt=0.05",
        ],
        L3D,
    );
}

#[test]
fn sedov_3d_mixed_faces() {
    matrix(
        "sedov 3-D 16^3 periodic x, reflecting y, outflow|reflecting z",
        "sedov",
        &[
            "domain.n=[16,16,16]",
            r#"domain.boundary=["periodic","reflecting",["outflow","reflecting"]]"#,
            "time.t_end=0.15",
            "output.dt=0.05",
        ],
        L3D,
    );
}

#[test]
fn mhd_blast_3d_mixed_faces() {
    // Fluid and field steps in 3D, the fluids' ghosts exchanged during the field steps, and
    // the floors firing (low beta); outflow faces along y.
    matrix(
        "mhd blast 3-D 16^3 periodic x, outflow y, periodic z",
        "mhd_blast",
        &[
            "domain.n=[16,16,16]",
            "domain.lo=[-0.5,-0.5,-0.5]",
            "domain.hi=[0.5,0.5,0.5]",
            r#"domain.boundary=["periodic","outflow","periodic"]"#,
            "problem.beta=0.0251",
            "time.t_end=0.2",
            "output.dt=0.05",
        ],
        L3D,
    );
}

/// The unsplit HLLD step (`mhd.flux = "hlld"`) in 3D with outflow faces along y, the floors
/// firing: every pass of the step reads three ghost layers, edges and corners included.
#[test]
fn unsplit_hlld_blast_3d_mixed_faces() {
    matrix(
        "unsplit hlld mhd blast 3-D 16^3 periodic x, outflow y, periodic z",
        "mhd_blast",
        &[
            "domain.n=[16,16,16]",
            "domain.lo=[-0.5,-0.5,-0.5]",
            "domain.hi=[0.5,0.5,0.5]",
            r#"domain.boundary=["periodic","outflow","periodic"]"#,
            "problem.beta=0.0251",
            "time.t_end=0.2",
            "time.cfl=0.4",
            "output.dt=0.05",
            "mhd.flux=\"hlld\"",
        ],
        L3D,
    );
}

/// The HLLC sweeps (`scheme.flux = "hllc"`): the positivity guard decides a face's flux from
/// the cells on both sides, so the cells beyond a block's or tile's end are checked too.
#[test]
fn hllc_sweeps_on_any_layout() {
    const H: &str = "scheme.flux=\"hllc\"";
    matrix("hllc sod outflow", "sod", &["domain.n=[64]", "output.dt=0.05", H], L1D);
    matrix(
        "hllc sound_wave isothermal",
        "sound_wave",
        &[
            "domain.n=[64]",
            r#"fluids.gas={kind="isothermal",sound_speed=1.0}"#,
            "problem.amplitude=1e-3",
            "output.dt=0.25",
            H,
        ],
        L1D,
    );
    let mut s2 = SEDOV_2D.to_vec();
    s2.extend([
        r#"domain.boundary=["periodic",["reflecting","outflow"]]"#,
        "time.t_end=0.3",
        "output.dt=0.05",
        H,
    ]);
    matrix("hllc sedov 2-D periodic x, reflecting|outflow y", "sedov", &s2, L2D);
    matrix(
        "hllc sedov 3-D 24^3 reflecting",
        "sedov",
        &[
            "domain.n=[24,24,24]",
            r#"domain.boundary=["reflecting","reflecting","reflecting"]"#,
            "time.t_end=0.15",
            "output.dt=0.05",
            H,
        ],
        L3D,
    );
}
