use impact_sim::{scene::Scene, BodyId, World};
fn main() {
    let text = std::env::args().nth(1).unwrap();
    let scene = Scene::load(&text).unwrap();
    let mut w = World::from_scene(&scene).unwrap();
    let id: u32 = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(1);
    for i in 0..scene.steps {
        let r = *w.step();
        if i % 20 == 0
            || i < 5
            || (std::env::var("FROM").is_ok()
                && i >= std::env::var("FROM").unwrap().parse::<u32>().unwrap()
                && i < std::env::var("FROM").unwrap().parse::<u32>().unwrap() + 12)
        {
            let b = w.body(BodyId(id)).unwrap();
            println!(
                "{i} p {:?} v {:?} pairs {} touching {} pts {} pen {:.4} ke {:.3} ms {:.3}",
                b.pose().translation,
                b.velocity(),
                r.candidate_pairs,
                r.touching_pairs,
                r.contact_points,
                r.max_penetration,
                w.kinetic_energy(),
                r.total_time().as_secs_f64() * 1e3
            );
        }
    }
}
