use crate::body::Body;
use crate::contacts::ContactPair;
use crate::scene::{BodyKind, SleepParams};

/// Buffers the sleep stage reuses from step to step.
#[derive(Default)]
pub(crate) struct Scratch {
    parent: Vec<u32>,
    /// Shortest rest time of the island's awake bodies (infinite if all sleep).
    island_rest: Vec<f32>,
}

fn find(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        // Path halving keeps the trees flat without recursion.
        let grand = parent[parent[i as usize] as usize];
        parent[i as usize] = grand;
        i = grand;
    }
    i
}

/// Islands are the dynamic bodies joined by touching contacts (static bodies do not
/// join islands). An island falls asleep when every awake body in it has rested for
/// `params.time`; a sleeping body in an island with a body that has not rested that long
/// wakes up, so a body that lands on a sleeping stack wakes the stack.
pub(crate) fn sleep(
    bodies: &mut [Body],
    contacts: &[ContactPair],
    params: &SleepParams,
    dt: f32,
    scratch: &mut Scratch,
) {
    let n = bodies.len();
    let (lin2, ang2) = (
        params.linear * params.linear,
        params.angular * params.angular,
    );
    for body in bodies.iter_mut().filter(|b| b.is_awake_dynamic()) {
        let resting = body.velocity.length_squared() <= lin2
            && body.angular_velocity.length_squared() <= ang2;
        body.sleep_time = if resting { body.sleep_time + dt } else { 0.0 };
    }
    let parent = &mut scratch.parent;
    parent.clear();
    parent.extend(0..n as u32);
    let dynamic = |b: &Body| b.alive && b.kind == BodyKind::Dynamic;
    for c in contacts.iter().filter(|c| c.touching) {
        if dynamic(&bodies[c.pair.lo as usize]) && dynamic(&bodies[c.pair.hi as usize]) {
            let (ra, rb) = (find(parent, c.pair.lo), find(parent, c.pair.hi));
            if ra != rb {
                // The smaller index becomes the root: deterministic whatever the order.
                let (lo, hi) = (ra.min(rb), ra.max(rb));
                parent[hi as usize] = lo;
            }
        }
    }
    let rest = &mut scratch.island_rest;
    rest.clear();
    rest.resize(n, f32::INFINITY);
    for (i, body) in bodies.iter().enumerate() {
        if body.is_awake_dynamic() {
            let r = find(parent, i as u32) as usize;
            rest[r] = rest[r].min(body.sleep_time);
        }
    }
    for (i, body) in bodies.iter_mut().enumerate() {
        if !dynamic(body) {
            continue;
        }
        let r = find(parent, i as u32) as usize;
        if rest[r] >= params.time {
            body.sleeping = true;
            body.velocity = glam::Vec3::ZERO;
            body.angular_velocity = glam::Vec3::ZERO;
        } else if body.sleeping {
            body.sleeping = false;
            body.sleep_time = 0.0;
        }
    }
}
