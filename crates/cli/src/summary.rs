//! What `impact run` and `impact bench` print.

use impact_report::median;
use impact_sim::pipeline::{Stage, StepReport};
use impact_sim::scene::Scene;
use impact_sim::World;
use serde::Serialize;
use std::fmt::Write;
use std::path::Path;

/// Mean milliseconds per step of one stage over a run.
#[derive(Serialize)]
pub struct StageTime {
    /// The stage's name.
    pub stage: &'static str,
    /// Mean wall time per step, ms.
    pub ms_per_step: f64,
}

/// The summary of an `impact run`.
#[derive(Serialize)]
pub struct RunSummary {
    /// Scene name.
    pub scene: String,
    /// Steps taken.
    pub steps: u64,
    /// Live bodies at the end.
    pub bodies: usize,
    /// Candidate pairs in the last step.
    pub candidate_pairs: usize,
    /// Touching pairs in the last step.
    pub touching_pairs: usize,
    /// Contact points in the last step.
    pub contact_points: usize,
    /// Largest candidate-pair count of any step.
    pub max_candidate_pairs: usize,
    /// Mean wall time per step, ms.
    pub ms_per_step: f64,
    /// The stages in the pipeline with their mean time.
    pub stages: Vec<StageTime>,
    /// Kinetic energy after the last step, J.
    pub final_kinetic_energy: f64,
    /// Deepest penetration seen in any step, m.
    pub max_penetration: f32,
    /// Deepest penetration in the last step, m.
    pub final_max_penetration: f32,
    /// Canonical state hash after the last step (hex).
    pub state_hash: String,
    #[serde(skip)]
    totals: [f64; Stage::COUNT],
    #[serde(skip)]
    ran: [bool; Stage::COUNT],
}

impl RunSummary {
    /// An empty summary for this scene.
    pub fn new(scene: &Scene, bodies: usize) -> RunSummary {
        RunSummary {
            scene: scene.name.clone(),
            steps: 0,
            bodies,
            candidate_pairs: 0,
            touching_pairs: 0,
            contact_points: 0,
            max_candidate_pairs: 0,
            ms_per_step: 0.0,
            stages: Vec::new(),
            final_kinetic_energy: 0.0,
            max_penetration: 0.0,
            final_max_penetration: 0.0,
            state_hash: String::new(),
            totals: [0.0; Stage::COUNT],
            ran: [false; Stage::COUNT],
        }
    }

    /// Adds one step's report.
    pub fn add(&mut self, r: &StepReport) {
        self.steps += 1;
        self.candidate_pairs = r.candidate_pairs;
        self.touching_pairs = r.touching_pairs;
        self.contact_points = r.contact_points;
        self.max_candidate_pairs = self.max_candidate_pairs.max(r.candidate_pairs);
        self.max_penetration = self.max_penetration.max(r.max_penetration);
        self.final_max_penetration = r.max_penetration;
        for stage in Stage::ALL {
            self.totals[stage as usize] += r.time(stage).as_secs_f64() * 1e3;
            self.ran[stage as usize] |= r.ran(stage);
        }
    }

    /// Fills in the end-of-run figures.
    pub fn finish(&mut self, world: &World) {
        let n = self.steps.max(1) as f64;
        self.bodies = world.body_count();
        self.final_kinetic_energy = world.kinetic_energy();
        self.state_hash = format!("{:016x}", world.state_hash());
        self.stages = Stage::ALL
            .into_iter()
            .filter(|&s| self.ran[s as usize])
            .map(|s| StageTime {
                stage: s.name(),
                ms_per_step: self.totals[s as usize] / n,
            })
            .collect();
        self.ms_per_step = self.totals.iter().sum::<f64>() / n;
    }

    /// The summary as an aligned two-column table.
    pub fn table(&self) -> String {
        let mut rows: Vec<(String, String)> = vec![
            ("scene".into(), self.scene.clone()),
            ("steps".into(), self.steps.to_string()),
            ("bodies".into(), self.bodies.to_string()),
            (
                "candidate pairs (last step)".into(),
                self.candidate_pairs.to_string(),
            ),
            (
                "touching pairs (last step)".into(),
                self.touching_pairs.to_string(),
            ),
            (
                "contact points (last step)".into(),
                self.contact_points.to_string(),
            ),
        ];
        for s in &self.stages {
            rows.push((
                format!("ms/step {}", s.stage),
                format!("{:.3}", s.ms_per_step),
            ));
        }
        rows.push(("ms/step total".into(), format!("{:.3}", self.ms_per_step)));
        rows.push((
            "final kinetic energy (J)".into(),
            format!("{:.6}", self.final_kinetic_energy),
        ));
        rows.push((
            "max penetration (m, any step)".into(),
            format!("{:.6}", self.max_penetration),
        ));
        rows.push((
            "max penetration (m, last step)".into(),
            format!("{:.6}", self.final_max_penetration),
        ));
        rows.push(("state hash".into(), self.state_hash.clone()));
        let width = rows.iter().map(|(k, _)| k.len()).max().unwrap_or(0);
        let mut out = String::new();
        for (k, v) in rows {
            let _ = writeln!(out, "{k:<width$}  {v}");
        }
        out
    }
}

/// Medians of one scene's benchmark.
pub struct BenchRow {
    scene: String,
    file: String,
    bodies: usize,
    steps: usize,
    step_ms: f64,
    stage_ms: [Option<f64>; Stage::COUNT],
}

impl BenchRow {
    /// Medians over the steps' reports.
    pub fn new(scene: &Scene, file: &Path, bodies: usize, reports: &[StepReport]) -> BenchRow {
        let mut per_step: Vec<f64> = reports
            .iter()
            .map(|r| r.total_time().as_secs_f64() * 1e3)
            .collect();
        let stage_ms = Stage::ALL.map(|s| {
            let mut times: Vec<f64> = reports
                .iter()
                .filter(|r| r.ran(s))
                .map(|r| r.time(s).as_secs_f64() * 1e3)
                .collect();
            (!times.is_empty()).then(|| median(&mut times))
        });
        BenchRow {
            scene: scene.name.clone(),
            file: file.display().to_string(),
            bodies,
            steps: reports.len(),
            // `impact bench` runs at least one step: never the empty median.
            step_ms: median(&mut per_step),
            stage_ms,
        }
    }
}

/// The benchmark rows as a table.
pub fn bench_table(rows: &[BenchRow]) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "{:<20} {:>8} {:>6} {:>10}",
        "scene", "bodies", "steps", "ms/step"
    );
    for s in Stage::ALL {
        let _ = write!(out, " {:>20}", s.name());
    }
    out.push('\n');
    for r in rows {
        let _ = write!(
            out,
            "{:<20} {:>8} {:>6} {:>10.3}",
            r.scene, r.bodies, r.steps, r.step_ms
        );
        for ms in r.stage_ms {
            match ms {
                Some(ms) => {
                    let _ = write!(out, " {ms:>20.3}");
                }
                None => {
                    let _ = write!(out, " {:>20}", "-");
                }
            }
        }
        out.push('\n');
    }
    out
}

/// Writes the benchmark rows as CSV to `file` (median ms; empty where a stage did not
/// run). Fields are quoted where needed: a scene name or path may hold commas or quotes.
pub fn write_bench_csv(rows: &[BenchRow], file: &Path) -> Result<(), csv::Error> {
    let mut out = csv::Writer::from_path(file)?;
    let mut header: Vec<String> = ["scene", "file", "bodies", "steps", "median_step_ms"]
        .map(String::from)
        .to_vec();
    header.extend(Stage::ALL.map(|s| format!("median_{}_ms", s.name())));
    out.write_record(&header)?;
    for r in rows {
        let mut record = vec![
            r.scene.clone(),
            r.file.clone(),
            r.bodies.to_string(),
            r.steps.to_string(),
            format!("{:.6}", r.step_ms),
        ];
        record.extend(
            r.stage_ms
                .map(|ms| ms.map_or_else(String::new, |ms| format!("{ms:.6}"))),
        );
        out.write_record(&record)?;
    }
    out.flush()?;
    Ok(())
}
