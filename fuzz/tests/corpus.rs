//! Every fuzz target on its committed inputs (`fixtures/fuzz/<target>/`: the seed corpus
//! and every crash ever found, kept as regression inputs), then on a fixed number of
//! seeded mutations of them, so the test command exercises each target briefly and
//! deterministically. Coverage-guided runs are `scripts/fuzz.sh SECONDS`.

use impact_fuzz::TARGETS;
use impact_rng::SplitMix64;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

/// Mutated inputs per target (a fraction of a second each in release).
const MUTATIONS: usize = 3_000;

fn corpus_dir(target: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fixtures/fuzz")
        .join(target)
}

fn corpus(target: &str) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(corpus_dir(target))
        .unwrap_or_else(|e| panic!("{target}: {e}"))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).unwrap())
        })
        .collect()
}

/// Bit patterns that reach edge cases of float code.
const SPECIAL: [f32; 10] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    f32::INFINITY,
    f32::NAN,
    f32::MAX,
    f32::MIN_POSITIVE,
    1e20,
    1e-30,
];

/// Tokens that reach edge cases of the text formats.
const TOKENS: [&str; 12] = [
    "1e39",
    "-0.0",
    "NaN",
    "inf",
    "4294967295",
    "(",
    ")",
    "[",
    "]",
    ",",
    "\"",
    "null",
];

fn mutate(rng: &mut SplitMix64, seeds: &[(String, Vec<u8>)]) -> Vec<u8> {
    let pick = |rng: &mut SplitMix64| -> Vec<u8> {
        if seeds.is_empty() {
            Vec::new()
        } else {
            seeds[rng.below(seeds.len() as u64) as usize].1.clone()
        }
    };
    let mut data = pick(rng);
    for _ in 0..1 + rng.below(8) {
        let len = data.len() as u64;
        let at = |rng: &mut SplitMix64| rng.below(len + 1) as usize;
        match rng.below(7) {
            0 if len > 0 => {
                let i = rng.below(len) as usize;
                data[i] ^= 1 << rng.below(8);
            }
            1 if len > 0 => {
                let i = rng.below(len) as usize;
                data[i] = rng.next_u64() as u8;
            }
            2 => {
                let i = at(rng);
                let n = 1 + rng.below(8) as usize;
                let bytes: Vec<u8> = (0..n).map(|_| rng.next_u64() as u8).collect();
                data.splice(i..i, bytes);
            }
            3 if len > 0 => {
                let i = rng.below(len) as usize;
                let j = (i + 1 + rng.below(16) as usize).min(data.len());
                data.drain(i..j);
            }
            4 if len >= 4 => {
                let i = rng.below(len - 3) as usize;
                let x = SPECIAL[rng.below(SPECIAL.len() as u64) as usize];
                data[i..i + 4].copy_from_slice(&x.to_bits().to_le_bytes());
            }
            5 => {
                let i = at(rng);
                let t = TOKENS[rng.below(TOKENS.len() as u64) as usize];
                data.splice(i..i, t.bytes());
            }
            _ => {
                // Splice: this input's head, another's tail.
                let other = pick(rng);
                let i = at(rng);
                let j = rng.below(other.len() as u64 + 1) as usize;
                data.truncate(i);
                data.extend_from_slice(&other[j..]);
            }
        }
    }
    data
}

/// Runs one input; a panic is reported with the input saved for reproduction.
fn check(target: &str, run: fn(&[u8]), label: &str, data: &[u8]) {
    if catch_unwind(AssertUnwindSafe(|| run(data))).is_err() {
        let saved = std::env::temp_dir().join(format!("impact-fuzz-{target}-{label}"));
        let _ = std::fs::write(&saved, data);
        panic!(
            "{target}: input {label} panicked (saved to {}; add it to fixtures/fuzz/{target}/ once fixed)",
            saved.display()
        );
    }
}

#[test]
fn every_target_passes_its_committed_corpus_and_crash_inputs() {
    for (target, run) in TARGETS {
        let seeds = corpus(target);
        assert!(!seeds.is_empty(), "{target}: no committed inputs");
        for (name, data) in &seeds {
            check(target, run, name, data);
        }
    }
}

#[test]
fn every_target_survives_seeded_mutations_of_its_corpus() {
    for (i, (target, run)) in TARGETS.into_iter().enumerate() {
        let seeds = corpus(target);
        let mut rng = SplitMix64::new(0x5eed_0000 + i as u64);
        for n in 0..MUTATIONS {
            let data = mutate(&mut rng, &seeds);
            check(target, run, &format!("mutation-{n}"), &data);
        }
    }
}

#[test]
fn every_target_has_a_libfuzzer_binary_and_a_corpus_folder() {
    let manifest =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml")).unwrap();
    for (target, _) in TARGETS {
        assert!(
            manifest.contains(&format!("name = \"{target}\"")),
            "{target}: no [[bin]] in fuzz/Cargo.toml"
        );
        assert!(
            corpus_dir(target).is_dir(),
            "{target}: no fixtures/fuzz/{target}/"
        );
    }
}
