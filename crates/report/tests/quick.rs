//! The report in quick mode: every table has a row for every volume, every figure is
//! finite, the files are written, and the orders theory fixes hold on every shape and
//! rotation (k-DOPs nest: 26 ⊂ 18 ⊂ 6 and 26 ⊂ 14 ⊂ 6 on shared axes; the OBB fit is
//! never larger than the AABB, whose axes are among its candidates; Welzl's ball is the
//! minimum, so never larger than Ritter's). No assertion is about time.

use impact_report::{run, Kind, Progress, Report, ReportConfig, BVH_KINDS};
use std::sync::OnceLock;

fn report() -> &'static Report {
    static REPORT: OnceLock<Report> = OnceLock::new();
    REPORT.get_or_init(|| {
        let dir = std::env::temp_dir().join("impact-report-quick");
        let _ = std::fs::remove_dir_all(&dir);
        run(&ReportConfig::quick(), &dir, &Progress::hidden()).expect("quick report")
    })
}

fn index(kind: Kind) -> usize {
    Kind::ALL.iter().position(|&k| k == kind).unwrap()
}

#[test]
fn every_table_has_a_row_for_every_volume() {
    let r = report();
    let kinds: Vec<Kind> = r.volumes.iter().map(|v| v.kind).collect();
    assert_eq!(kinds, Kind::ALL.to_vec());
    let kinds: Vec<Kind> = r.cost.iter().map(|v| v.kind).collect();
    assert_eq!(kinds, BVH_KINDS.to_vec());
    // Quick mode builds every kind on every mesh.
    for mesh in ["teapot-in-stadium", "terrain", "torus"] {
        let kinds: Vec<Kind> = r
            .bvh_volumes
            .iter()
            .filter(|v| v.mesh == mesh)
            .map(|v| v.kind)
            .collect();
        assert_eq!(kinds, BVH_KINDS.to_vec(), "{mesh}");
    }
    assert_eq!(r.shapes.len(), 5, "one row per fixture shape");
    for s in &r.shapes {
        assert_eq!(s.rho.len(), Kind::ALL.len(), "{}", s.shape);
    }
    for kind in Kind::ALL {
        assert!(
            r.markdown.contains(&format!("| {} |", kind.name())),
            "{} missing from the markdown",
            kind.name()
        );
    }
}

#[test]
fn every_figure_is_finite_and_in_range() {
    let r = report();
    for v in &r.volumes {
        let name = v.kind.name();
        for (what, x) in [
            ("overlap", v.overlap_ns),
            ("ray", v.ray_ns),
            ("fit", v.fit_ns),
            ("rebound", v.rebound_ns),
        ] {
            assert!(x.is_finite() && x > 0.0, "{name} {what} = {x}");
        }
        assert!(v.rho_worst > 0.0 && v.rho_worst <= v.rho_mean, "{name}");
        assert!(v.rho_mean <= 1.0 + 1e-5, "{name} ρ {}", v.rho_mean);
        assert!((0.0..=1.0).contains(&v.false_positive_rate), "{name}");
        // A bound must contain its shape: poses inside contact are always overlapping.
        assert_eq!(v.false_negatives, 0, "{name} missed overlapping poses");
        assert!(v.bytes > 0);
    }
    for c in &r.cost {
        let name = c.kind.name();
        for x in [c.node_tests, c.c_v, c.predicted_us, c.measured_us] {
            assert!(x.is_finite() && x > 0.0, "{name}: {c:?}");
        }
        assert!(c.primitive_tests.is_finite() && c.overlapping_pairs.is_finite());
    }
    // The exact answer does not depend on the volumes in the tree.
    let hits = r.cost[0].overlapping_pairs;
    assert!(r.cost.iter().all(|c| c.overlapping_pairs == hits));
    for v in &r.bvh_volumes {
        for x in [
            v.build_ms,
            v.bytes_per_triangle,
            v.nodes,
            v.triangles_tested,
            v.c_v,
            v.c_p,
            v.predicted_ns,
            v.measured_ns,
            v.library_ns,
        ] {
            assert!(x.is_finite() && x > 0.0, "{v:?}");
        }
        // Every kind answers the same rays.
        let first = r.bvh_volumes.iter().find(|w| w.mesh == v.mesh).unwrap();
        assert_eq!(v.hits, first.hits, "{v:?}");
        assert!(v.hits > 0, "{v:?}");
    }
    for b in &r.broad {
        assert!(b.ms_per_frame.is_finite() && b.ms_per_frame > 0.0, "{b:?}");
    }
    for row in r.grid_sweep.iter().chain(&r.bvh_sweep) {
        assert!(row.ms_per_frame.is_finite() && row.ms_per_frame > 0.0);
        assert!(row.touching <= row.reported && row.reported <= row.candidates + row.touching);
        assert!(row.not_touching <= row.candidates);
    }
    for s in &r.solver {
        assert!(s.ms_per_step > 0.0 && s.max_penetration.is_finite() && s.drift.is_finite());
    }
    assert_eq!(r.reduction.len(), 4);
    for s in &r.reduction {
        assert!(s.ms_per_step > 0.0 && s.points_per_pair.is_finite() && s.drift.is_finite());
        assert!(s.displacement.is_finite() && s.displacement >= 0.0);
        // Reduced manifolds hold at most 4 points.
        if s.reduced {
            assert!(s.points_per_pair <= 4.0, "{s:?}");
        }
    }
    assert_eq!(r.shift[0].offset, 0.0);
    assert_eq!(r.shift[0].pose_error, 0.0);
    for s in &r.shift {
        assert!(s.pose_error.is_finite() && s.jitter.is_finite() && s.drift.is_finite());
    }
}

#[test]
fn every_phase_reports_the_same_pairs() {
    let r = report();
    for n in r.broad.iter().map(|b| b.bodies) {
        let counts: Vec<usize> = r
            .broad
            .iter()
            .filter(|b| b.bodies == n)
            .map(|b| b.pairs)
            .collect();
        assert!(
            counts.windows(2).all(|w| w[0] == w[1]),
            "N = {n}: {counts:?}"
        );
    }
    let reported = r.grid_sweep[0].reported;
    assert!(r
        .grid_sweep
        .iter()
        .chain(&r.bvh_sweep)
        .all(|s| s.reported == reported));
}

/// ρ_a ≥ ρ_b on every shape and rotation, up to the rounding of the volume computations.
fn assert_tighter(a: Kind, b: Kind) {
    for s in &report().shapes {
        for (ra, rb) in s.rho[index(a)].iter().zip(&s.rho[index(b)]) {
            assert!(
                *ra >= rb * (1.0 - 1e-5),
                "{}: {} ρ {ra} < {} ρ {rb}",
                s.shape,
                a.name(),
                b.name()
            );
        }
    }
}

#[test]
fn kdop_tightness_nests_26_18_14_6() {
    assert_tighter(Kind::Kdop26, Kind::Kdop18);
    assert_tighter(Kind::Kdop18, Kind::Kdop6);
    assert_tighter(Kind::Kdop26, Kind::Kdop14);
    assert_tighter(Kind::Kdop14, Kind::Kdop6);
}

#[test]
fn obb_never_looser_than_aabb_and_welzl_never_looser_than_ritter() {
    assert_tighter(Kind::Obb, Kind::Aabb);
    assert_tighter(Kind::Sphere, Kind::SphereRitter);
    // The 6-DOP is the AABB.
    for s in &report().shapes {
        for (a, b) in s.rho[index(Kind::Kdop6)]
            .iter()
            .zip(&s.rho[index(Kind::Aabb)])
        {
            assert!((a - b).abs() <= 1e-5 * b, "{}: {a} vs {b}", s.shape);
        }
    }
}

#[test]
fn files_are_written_and_linked() {
    let r = report();
    assert!(r.files[0].ends_with("report.md"));
    assert!(r.files.len() >= 6);
    for f in &r.files {
        let text = std::fs::read_to_string(f).unwrap();
        assert!(!text.is_empty(), "{}", f.display());
        if f.extension().is_some_and(|e| e == "svg") {
            assert!(text.contains("<svg"), "{}", f.display());
            let name = f.file_name().unwrap().to_string_lossy();
            assert!(
                r.markdown.contains(&format!("]({name})")),
                "{name} not embedded"
            );
        }
    }
    assert!(r.markdown.contains(&r.machine.commit));
    assert!(r.markdown.contains(&r.machine.date));
}
