//! The code shown in the documents is the shipped code: in `docs/*.md`, a fenced block
//! preceded by `<!-- file: PATH -->` must equal the file PATH (relative to the repository),
//! and one preceded by `<!-- excerpt: PATH -->` must appear in PATH as consecutive lines
//! (compared with leading and trailing blanks trimmed). The worked example of
//! `docs/developing.md` ("How to add a problem") is kept true this way.

use std::path::Path;

/// (marker kind, path, block text, document, line) of every marked block of `doc`.
fn marked_blocks(doc: &Path) -> Vec<(String, String, String, String, usize)> {
    let text = std::fs::read_to_string(doc).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let mut out = vec![];
    let mut i = 0;
    while i < lines.len() {
        let l = lines[i].trim();
        let kind = ["file", "excerpt"]
            .into_iter()
            .find(|k| l.starts_with(&format!("<!-- {k}: ")));
        if let Some(kind) = kind {
            let path = l[format!("<!-- {kind}: ").len()..]
                .trim_end_matches("-->")
                .trim()
                .to_string();
            let start = i + 1;
            assert!(
                lines.get(start).is_some_and(|f| f.starts_with("```")),
                "{}:{}: the marker must be followed by a fenced block",
                doc.display(),
                i + 1
            );
            let end = (start + 1..lines.len())
                .find(|&k| lines[k].starts_with("```"))
                .unwrap_or_else(|| panic!("{}:{}: unterminated block", doc.display(), start + 1));
            let block = lines[start + 1..end].join("\n");
            out.push((kind.to_string(), path, block, doc.display().to_string(), i + 1));
            i = end;
        }
        i += 1;
    }
    out
}

#[test]
fn code_in_the_docs_is_the_shipped_code() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut blocks = vec![];
    for e in std::fs::read_dir(root.join("docs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "md") {
            blocks.extend(marked_blocks(&p));
        }
    }
    // The worked example shows the problem, its registration, its scene and its test.
    for f in [
        "src/problems/gaussian_pulse.rs",
        "src/problems/mod.rs",
        "run/gaussian_pulse/problem.toml",
        "tests/gaussian_pulse.rs",
    ] {
        assert!(blocks.iter().any(|b| b.1 == f), "the guide shows no block of {f}");
    }
    let mut bad = vec![];
    for (kind, path, block, doc, line) in &blocks {
        let file = std::fs::read_to_string(root.join(path)).unwrap_or_else(|e| panic!("{doc}:{line}: {path}: {e}"));
        let ok = if kind == "file" {
            file.trim_end() == block.trim_end()
        } else {
            let want: Vec<&str> = block.lines().map(str::trim).collect();
            let have: Vec<&str> = file.lines().map(str::trim).collect();
            !want.is_empty() && have.windows(want.len()).any(|w| w == want.as_slice())
        };
        if !ok {
            bad.push(format!(
                "{doc}:{line}: the block of {path} ({kind}) differs from the file"
            ));
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}
