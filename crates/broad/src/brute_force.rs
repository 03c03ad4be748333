//! The O(n²) oracle: every pair tested, in id order.

use crate::{boxes_overlap, BroadPhase, FastRay, Pair};
use impact_narrow::{Aabb, Ray};

/// Tests every pair of bodies. The reference every other phase must match exactly; also
/// the fastest choice below a few dozen bodies.
///
/// ```
/// use impact_broad::{BroadPhase, BruteForce, Pair};
/// use impact_narrow::Aabb;
/// use glam::Vec3;
/// let mut bf = BruteForce::new();
/// bf.insert(7, Aabb::new(Vec3::ZERO, Vec3::ONE).unwrap());
/// bf.insert(2, Aabb::new(Vec3::ONE, Vec3::splat(2.0)).unwrap()); // touching corners count
/// let mut out = Vec::new();
/// bf.pairs(&mut out);
/// assert_eq!(out, vec![Pair::new(2, 7)]);
/// ```
#[derive(Debug, Default, Clone)]
pub struct BruteForce {
    boxes: Vec<Option<Aabb>>,
    alive: Vec<(u32, Aabb)>,
}

impl BruteForce {
    /// An empty oracle.
    pub fn new() -> Self {
        Self::default()
    }

    /// The box of `id`, if present.
    pub fn get(&self, id: u32) -> Option<&Aabb> {
        self.boxes.get(id as usize).and_then(|b| b.as_ref())
    }

    fn gather(&mut self) {
        self.alive.clear();
        for (id, b) in self.boxes.iter().enumerate() {
            if let Some(b) = b {
                self.alive.push((id as u32, *b));
            }
        }
    }
}

impl BroadPhase for BruteForce {
    fn insert(&mut self, id: u32, aabb: Aabb) {
        let i = id as usize;
        if i >= self.boxes.len() {
            self.boxes.resize(i + 1, None);
        }
        self.boxes[i] = Some(aabb);
    }

    fn update(&mut self, id: u32, aabb: Aabb) {
        if let Some(slot @ Some(_)) = self.boxes.get_mut(id as usize) {
            *slot = Some(aabb);
        }
    }

    fn remove(&mut self, id: u32) {
        if let Some(slot) = self.boxes.get_mut(id as usize) {
            *slot = None;
        }
    }

    fn pairs(&mut self, out: &mut Vec<Pair>) {
        out.clear();
        self.gather();
        // Ascending ids on both loops give `(lo, hi)` order without a sort.
        for (i, (a, ba)) in self.alive.iter().enumerate() {
            for (b, bb) in &self.alive[i + 1..] {
                if boxes_overlap(ba, bb) {
                    out.push(Pair { lo: *a, hi: *b });
                }
            }
        }
    }

    fn ray_traverse(&self, ray: &Ray, mut max_t: f32, visit: &mut dyn FnMut(u32, f32) -> f32) {
        let fast = FastRay::new(ray);
        for (id, b) in self.boxes.iter().enumerate() {
            if let Some(t) = b.as_ref().and_then(|b| fast.enters(b, max_t)) {
                max_t = visit(id as u32, t).min(max_t);
            }
        }
    }

    fn aabb_traverse(&self, aabb: &Aabb, visit: &mut dyn FnMut(u32)) {
        for (id, b) in self.boxes.iter().enumerate() {
            if matches!(b, Some(b) if boxes_overlap(b, aabb)) {
                visit(id as u32);
            }
        }
    }
}
