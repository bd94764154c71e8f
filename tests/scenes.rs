//! Every shipped scene (`run/*/problem.toml`) runs as shipped, on 2 ranks, to its end with
//! exit code 0, a summary, and nothing reported at warning level or above: a scene a user
//! starts from runs clean.

mod common;

use common::*;

#[test]
fn every_shipped_scene_runs_clean() {
    let run = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("run");
    let mut scenes: Vec<_> = std::fs::read_dir(&run)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path().join("problem.toml"))
        .filter(|p| p.exists())
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 21, "found only {} scenes in run/", scenes.len());
    let mut bad = vec![];
    for p in &scenes {
        let d = tmp();
        // Not quiet: information is printed too, so a warning cannot hide among it.
        let o = mpirun(2).arg(p).arg("-o").arg(d.path()).output().unwrap();
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        let name = p.parent().unwrap().file_name().unwrap().to_string_lossy().to_string();
        if !o.status.success() {
            bad.push(format!("{name}: exit {:?}\n{text}", o.status.code()));
        } else if text.contains("WARN") || text.contains("ERROR") || text.to_lowercase().contains("warning") {
            bad.push(format!("{name}: warns\n{text}"));
        } else if !d.path().join("summary.json").exists() {
            bad.push(format!("{name}: no summary.json"));
        }
    }
    assert!(bad.is_empty(), "scenes that do not run clean:\n{}", bad.join("\n"));
}
