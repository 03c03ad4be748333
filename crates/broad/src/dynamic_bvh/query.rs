//! AABB and ray queries.

use super::{DynamicBvh, NULL};
use crate::brute_force::sort_ray_candidates;
use crate::{boxes_overlap, ray_enters, BroadQuery, RayCandidate};
use impact_narrow::{Aabb, Ray};

impl DynamicBvh {
    fn query_node(&self, node: u32, aabb: &Aabb, out: &mut Vec<u32>) {
        let n = &self.nodes[node as usize];
        if !boxes_overlap(&n.aabb, aabb) {
            return;
        }
        if n.is_leaf() {
            if !self.stale[n.body as usize] && boxes_overlap(&self.tight[n.body as usize], aabb) {
                out.push(n.body);
            }
        } else {
            self.query_node(n.child[0], aabb, out);
            self.query_node(n.child[1], aabb, out);
        }
    }

    fn ray_node(&self, node: u32, ray: &Ray, max_t: f32, out: &mut Vec<RayCandidate>) {
        let n = &self.nodes[node as usize];
        if ray_enters(ray, &n.aabb, max_t).is_none() {
            return;
        }
        if n.is_leaf() {
            let id = n.body;
            if !self.stale[id as usize] {
                if let Some(t) = ray_enters(ray, &self.tight[id as usize], max_t) {
                    out.push(RayCandidate { id, t });
                }
            }
        } else {
            self.ray_node(n.child[0], ray, max_t, out);
            self.ray_node(n.child[1], ray, max_t, out);
        }
    }
}

impl BroadQuery for DynamicBvh {
    fn query_aabb(&self, aabb: &Aabb, out: &mut Vec<u32>) {
        out.clear();
        if self.root != NULL {
            self.query_node(self.root, aabb, out);
        }
        // Bodies not yet (re)placed are not reachable through their ancestors' boxes.
        for &id in &self.stale_ids {
            let i = id as usize;
            if self.present[i] && boxes_overlap(&self.tight[i], aabb) {
                out.push(id);
            }
        }
        out.sort_unstable();
    }

    fn ray_cast(&self, ray: &Ray, max_t: f32, out: &mut Vec<RayCandidate>) {
        out.clear();
        if self.root != NULL {
            self.ray_node(self.root, ray, max_t, out);
        }
        for &id in &self.stale_ids {
            let i = id as usize;
            if self.present[i] {
                if let Some(t) = ray_enters(ray, &self.tight[i], max_t) {
                    out.push(RayCandidate { id, t });
                }
            }
        }
        sort_ray_candidates(out);
    }
}
