//! The speed-against-error study (`piernik-study`) and its figure (`piernik-plot speed`):
//! a short ladder of Sod and the MHD fast wave runs, its errors against the exact solutions
//! (falling with resolution, at the values the solver tests measure), the table and the
//! figures; the Brio–Wu tube against a fine run; bad arguments refused.

mod common;
use common::tmp;
use std::process::Command;

fn study() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_piernik-study"));
    c.env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("OMPI_MCA_pml", "ob1")
        .env("OMPI_MCA_btl", "self,vader")
        .arg("--bin")
        .arg(env!("CARGO_BIN_EXE_piernik-mpi"));
    c
}

/// The side-by-side Athena++ ladder of Sod shipped with the docs.
fn peer() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/peers/athena_sod.csv")
}

#[test]
fn short_ladder_table_and_figures() {
    let d = tmp();
    let out = d.path().join("report");
    let o = study()
        .args([
            "--max-n",
            "128",
            "--repeat",
            "1",
            "--cases",
            "sod,mhd_fast_wave",
            "--fluxes",
            "rtvd,hllc",
            "--out",
        ])
        .arg(&out)
        .arg("--peer")
        .arg(peer())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("speed_error.csv")).unwrap();
    let rows: Vec<Vec<String>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    // (sod with 2 fluxes, mhd_fast_wave with RTVD alone: HLLC is the gas fluids' flux) x 4
    // limiters x 2 CFL x 2 resolutions
    assert_eq!(rows.len(), 48, "{text}");
    let get = |case: &str, flux: &str, lim: &str, cfl: &str, n: &str| -> f64 {
        let r = rows
            .iter()
            .find(|r| r[0] == case && r[1] == flux && r[2] == lim && r[3] == cfl && r[4] == n)
            .unwrap_or_else(|| panic!("no row {case} {flux} {lim} {cfl} {n}"));
        let wall: f64 = r[7].parse().unwrap();
        assert!(wall > 0.0, "whole-process time {wall}");
        r[8].parse().unwrap()
    };
    for (case, flux) in [("sod", "rtvd"), ("sod", "hllc"), ("mhd_fast_wave", "rtvd")] {
        for lim in ["vanleer", "minmod", "moncen", "superbee"] {
            for cfl in ["0.5", "0.8"] {
                let (e64, e128) = (get(case, flux, lim, cfl, "64"), get(case, flux, lim, cfl, "128"));
                assert!(e128 < e64, "{case} {flux} {lim} {cfl}: {e64} -> {e128}");
            }
        }
    }
    // Sod at N = 128 (van Leer, CFL 0.8, t = 0.25 on [-0.5, 0.5]): L1(rho) 5.89e-3 measured;
    // HLLC 3.32e-3 (below Athena++'s 3.46e-3).
    let sod = get("sod", "rtvd", "vanleer", "0.8", "128");
    assert!(sod > 4e-3 && sod < 7e-3, "sod L1 {sod}");
    let sod = get("sod", "hllc", "vanleer", "0.8", "128");
    assert!(sod > 2e-3 && sod < 3.46e-3, "sod hllc L1 {sod}");
    // The fast wave converges at second order: 64 -> 128 by about 4.
    let r =
        get("mhd_fast_wave", "rtvd", "vanleer", "0.8", "64") / get("mhd_fast_wave", "rtvd", "vanleer", "0.8", "128");
    assert!(r > 3.4 && r < 4.6, "fast wave ratio {r}");
    let summary = std::fs::read_to_string(out.join("speed_error.txt")).unwrap();
    // The peer's errors (Athena++ on this Sod, N = 128 .. 2048): this code's time to reach the
    // first of them from the ladder (the others lie below its N = 128 error).
    assert!(summary.contains("sod against Athena++ ed4d1e3"), "{summary}");
    assert!(summary.contains("N  128: L1 3.46e-3"), "{summary}");
    // The figures.
    let prefix = out.join("speed_");
    let o = Command::new(env!("CARGO_BIN_EXE_piernik-plot"))
        .arg("speed")
        .arg(out.join("speed_error.csv"))
        .arg("--peer")
        .arg(peer())
        .arg("-o")
        .arg(&prefix)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for case in ["sod", "mhd_fast_wave"] {
        let png = out.join(format!("speed_{case}.png"));
        let bytes = std::fs::read(&png).unwrap();
        assert!(
            bytes.starts_with(b"\x89PNG") && bytes.len() > 10_000,
            "{}",
            png.display()
        );
    }
}

/// A case without an exact solution (Brio–Wu): the fine run written by `--write-reference`,
/// the RTVD and HLLD ladders scored against it, and `--score` of another density.
#[test]
fn brio_wu_against_a_fine_run() {
    let d = tmp();
    let fine = d.path().join("bw512.bin");
    let o = study()
        .args([
            "--cases",
            "brio_wu",
            "--ns",
            "512",
            "--fluxes",
            "hlld",
            "--limiters",
            "moncen",
        ])
        .args(["--cfls", "0.8", "--repeat", "1", "--write-reference"])
        .arg(&fine)
        .arg("--out")
        .arg(d.path().join("ref"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::metadata(&fine).unwrap().len(), 512 * 8);
    let reference = format!("brio_wu={}", fine.display());
    let out = d.path().join("report");
    let o = study()
        .args([
            "--cases",
            "brio_wu",
            "--ns",
            "64,128",
            "--fluxes",
            "rtvd,hllc,hlld",
            "--limiters",
        ])
        .args([
            "vanleer",
            "--cfls",
            "0.8",
            "--repeat",
            "1",
            "--reference",
            &reference,
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("speed_error.csv")).unwrap();
    let l1 = |flux: &str, n: &str| -> f64 {
        let r: Vec<&str> = text
            .lines()
            .map(|l| l.split(',').collect::<Vec<_>>())
            .find(|r| r[0] == "brio_wu" && r[1] == flux && r[4] == n)
            .unwrap_or_else(|| panic!("no row {flux} {n}: {text}"))
            .clone();
        r[8].parse().unwrap()
    };
    // RTVD and HLLD (not HLLC, the gas fluids' flux): 2 fluxes x 2 resolutions.
    assert_eq!(text.lines().count(), 5, "{text}");
    for flux in ["rtvd", "hlld"] {
        let (e64, e128) = (l1(flux, "64"), l1(flux, "128"));
        assert!(e128 < e64 && e64 < 5e-2 && e128 > 1e-3, "{flux}: {e64} -> {e128}");
    }
    // --score: the fine run against itself, and a density the reference does not cover.
    let score = |raw: &std::path::Path| {
        study()
            .args(["--cases", "brio_wu", "--reference", &reference, "--score"])
            .arg(raw)
            .output()
            .unwrap()
    };
    let o = score(&fine);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim().parse::<f64>().unwrap(), 0.0);
    let odd = d.path().join("odd.bin");
    std::fs::write(&odd, [0u8; 8 * 300]).unwrap();
    let o = score(&odd);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("must be a multiple of N"));
    // Without a reference the case is refused.
    let o = study()
        .args(["--cases", "brio_wu", "--out"])
        .arg(d.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("give --reference brio_wu=RAW"));
}

#[test]
fn bad_arguments_are_refused() {
    let d = tmp();
    let o = study()
        .args(["--cases", "sod,bogus", "--out"])
        .arg(d.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--cases: 'bogus' is not one of"));
    let csv = d.path().join("t.csv");
    std::fs::write(&csv, "a,b\n1,2\n").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_piernik-plot"))
        .arg("speed")
        .arg(&csv)
        .arg("-o")
        .arg(d.path().join("x_"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a piernik-study table"));
}
