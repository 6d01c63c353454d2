//! Every input the fuzzers keep (fuzz/corpus/<target>/) and every crash they found, saved as
//! a regression (fuzz/regressions/<target>/), through the targets' bodies on stable: a fixed
//! crash stays fixed without nightly, and the whole corpus is replayed in CI.

use std::path::Path;

use matcap_core::fuzzing;

/// A fuzz target's body: any bytes in, a panic the only failure.
type Body = fn(&[u8]);

const TARGETS: [(&str, Body); 6] = [
    ("recipe_json", fuzzing::recipe_json),
    ("painting_json", fuzzing::painting_json),
    ("texture_file", fuzzing::texture_file),
    ("environment_file", fuzzing::environment_file),
    ("matcap_file", fuzzing::matcap_file),
    ("mesh_file", fuzzing::mesh_file),
];

/// The files directly in `folder`, sorted; none if it is missing.
fn inputs(folder: &Path) -> Vec<std::path::PathBuf> {
    let mut files: Vec<_> = std::fs::read_dir(folder)
        .map(|entries| entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_file()).collect())
        .unwrap_or_default();
    files.sort();
    files
}

#[test]
fn every_saved_fuzz_input_runs_clean() {
    let fuzz = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz");
    let mut failed = Vec::new();
    for (target, body) in TARGETS {
        let corpus = inputs(&fuzz.join("corpus").join(target));
        // The seeds are part of the repository: a target without any is a setup error.
        assert!(!corpus.is_empty(), "fuzz/corpus/{target} has no inputs");
        for path in corpus.iter().chain(&inputs(&fuzz.join("regressions").join(target))) {
            let data = std::fs::read(path).unwrap();
            if std::panic::catch_unwind(|| body(&data)).is_err() {
                failed.push(format!("{target}: {}", path.display()));
            }
        }
    }
    assert!(failed.is_empty(), "inputs that panic:\n{}", failed.join("\n"));
}
