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

fn dynamic(b: &Body) -> bool {
    b.alive && b.kind == BodyKind::Dynamic
}

/// A kinematic body that moves in this step, touching as a solid.
fn pushes(b: &Body) -> bool {
    b.alive
        && b.kind == BodyKind::Kinematic
        && !b.sensor
        && (b.velocity != glam::Vec3::ZERO || b.angular_velocity != glam::Vec3::ZERO)
}

/// Joins the dynamic bodies in touching, non-sensor contact into islands (union-find in
/// `parent`, each root its island's smallest index).
fn islands(bodies: &[Body], contacts: &[ContactPair], parent: &mut Vec<u32>) {
    parent.clear();
    parent.extend(0..bodies.len() as u32);
    let joins = |b: &Body| dynamic(b) && !b.sensor;
    for c in contacts.iter().filter(|c| c.touching) {
        if joins(&bodies[c.pair.lo as usize]) && joins(&bodies[c.pair.hi as usize]) {
            let (ra, rb) = (find(parent, c.pair.lo), find(parent, c.pair.hi));
            if ra != rb {
                // The smaller index becomes the root: deterministic whatever the order.
                let (lo, hi) = (ra.min(rb), ra.max(rb));
                parent[hi as usize] = lo;
            }
        }
    }
}

/// Wakes the body `index` and every body it has a contact with (touching or not),
/// each with its whole island: after an edit of `index` (a teleport, a removal, a new
/// kind) nothing that rested on it may stay asleep where it was. Runs on edits, not in
/// steps: O(bodies + contacts).
pub(crate) fn wake_touching(
    bodies: &mut [Body],
    contacts: &[ContactPair],
    index: u32,
    scratch: &mut Scratch,
) {
    let involved = |c: &ContactPair| c.pair.lo == index || c.pair.hi == index;
    if !contacts.iter().any(involved) {
        // Alone: only its own island, which is itself.
        let body = &mut bodies[index as usize];
        body.sleeping = false;
        body.sleep_time = 0.0;
        return;
    }
    islands(bodies, contacts, &mut scratch.parent);
    let parent = &mut scratch.parent;
    // `island_rest` doubles as the set of islands to wake (0: wake).
    let wake = &mut scratch.island_rest;
    wake.clear();
    wake.resize(bodies.len(), 1.0);
    let mut mark = |i: u32, parent: &mut [u32]| {
        let r = find(parent, i) as usize;
        wake[r] = 0.0;
    };
    mark(index, parent);
    for c in contacts {
        if c.pair.lo == index {
            mark(c.pair.hi, parent);
        } else if c.pair.hi == index {
            mark(c.pair.lo, parent);
        }
    }
    for (i, body) in bodies.iter_mut().enumerate() {
        if body.sleeping && wake[find(parent, i as u32) as usize] == 0.0 {
            body.sleeping = false;
            body.sleep_time = 0.0;
        }
    }
}

/// Islands are the dynamic bodies joined by touching contacts (static bodies do not
/// join islands). An island falls asleep when every awake body in it has rested for
/// `params.time`; a sleeping body in an island with a body that has not rested that long
/// wakes up, so a body that lands on a sleeping stack wakes the stack.
pub(crate) fn sleep(
    bodies: &mut [Body],
    contacts: &[ContactPair],
    kinematic: bool,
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
    islands(bodies, contacts, &mut scratch.parent);
    let parent = &mut scratch.parent;
    let rest = &mut scratch.island_rest;
    rest.clear();
    rest.resize(n, f32::INFINITY);
    for (i, body) in bodies.iter().enumerate() {
        if body.is_awake_dynamic() {
            let r = find(parent, i as u32) as usize;
            rest[r] = rest[r].min(body.sleep_time);
        }
    }
    // A moving kinematic body keeps what it touches awake: a platform does not leave
    // its load asleep in the air.
    if kinematic {
        for c in contacts.iter().filter(|c| c.touching) {
            let (a, b) = (&bodies[c.pair.lo as usize], &bodies[c.pair.hi as usize]);
            for (k, other, i) in [(a, b, c.pair.hi), (b, a, c.pair.lo)] {
                if pushes(k) && dynamic(other) && !other.sensor {
                    let r = find(parent, i) as usize;
                    rest[r] = 0.0;
                }
            }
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
