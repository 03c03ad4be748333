//! Feature ids: which vertex, edge or face of each shape produced a contact point.
//!
//! A contact's `feature` is a `u32` whose high 16 bits describe shape a's feature and
//! low 16 bits shape b's. Each half is a kind tag in its top 4 bits ([`WHOLE`],
//! [`vertex`], [`edge`], [`face`]) and an index below it. Swapping the two shapes swaps
//! the halves ([`swapped`]), so an id means the same thing in either argument order.
//!
//! Box indices: vertex `v` has bit `k` set when it sits at `+h` on local axis `k`; face
//! `2k + 1` is the `+k` face and `2k` the `-k` face; the edge along axis `k` is
//! `4k + s1 + 2 s2` where `s1`, `s2` are the signs (1 = positive) on axes `k+1`, `k+2`
//! (mod 3). Capsule: vertices 0 and 1 are the segment ends, edge 0 the segment (against
//! a convex polytope, edges 0 and 1 are the first and second cut of a lying capsule's
//! span). Convex polytopes use their own vertex, edge and face indices. Planes show
//! `face(0)` and spheres [`WHOLE`].

/// The shape as a whole (a sphere, or a feature that needs no index).
pub const WHOLE: u16 = 0;

/// The code of vertex `i`.
///
/// ```
/// use impact_narrow::contact::feature::{pair, swapped, vertex, face};
/// let id = pair(vertex(3), face(1));
/// assert_eq!(swapped(id), pair(face(1), vertex(3)));
/// ```
pub const fn vertex(i: u16) -> u16 {
    0x1000 | (i & 0x0fff)
}

/// The code of edge `i`.
pub const fn edge(i: u16) -> u16 {
    0x2000 | (i & 0x0fff)
}

/// The code of face `i`.
pub const fn face(i: u16) -> u16 {
    0x3000 | (i & 0x0fff)
}

/// The id of a point made by feature `a` of shape a and feature `b` of shape b.
pub const fn pair(a: u16, b: u16) -> u32 {
    ((a as u32) << 16) | b as u32
}

/// The same id seen with the shapes in the other order.
pub const fn swapped(id: u32) -> u32 {
    id.rotate_left(16)
}

/// Shape a's half of an id.
pub const fn of_a(id: u32) -> u16 {
    (id >> 16) as u16
}

/// Shape b's half of an id.
pub const fn of_b(id: u32) -> u16 {
    id as u16
}

/// Box vertex on the `+` side of every axis whose bit is set in `positive`.
#[inline]
pub(crate) fn box_vertex(positive: u8) -> u16 {
    vertex((positive & 0b111) as u16)
}

/// Box edge along `axis`; the sides of the two other axes come from the bits of
/// `positive` (bit k set = `+` side of axis k). Bit masks, not `[bool; 3]`: the arrays'
/// byte stores at computed indices stall the clipping loop on store forwarding.
#[inline]
pub(crate) fn box_edge(axis: usize, positive: u8) -> u16 {
    let s1 = (positive >> ((axis + 1) % 3)) & 1;
    let s2 = (positive >> ((axis + 2) % 3)) & 1;
    edge(4 * axis as u16 + s1 as u16 + 2 * s2 as u16)
}

/// `bits` with bit `axis` set to `plus`.
#[inline]
pub(crate) fn with_side(bits: u8, axis: usize, plus: bool) -> u8 {
    (bits & !(1 << axis)) | ((plus as u8) << axis)
}

/// Box face with outward normal `±axis`.
#[inline]
pub(crate) fn box_face(axis: usize, positive: bool) -> u16 {
    face(2 * axis as u16 + positive as u16)
}

/// The box feature whose normal cone is spanned by the axes in `mask` (bit `k` = axis
/// `k` involved): one axis a face, two an edge along the third, three a vertex; signs
/// from `positive`.
#[inline]
pub(crate) fn box_feature_of_axes(mask: u32, positive: u8) -> u16 {
    match mask {
        0b001 => box_face(0, positive & 1 != 0),
        0b010 => box_face(1, positive & 2 != 0),
        0b100 => box_face(2, positive & 4 != 0),
        0b110 => box_edge(0, positive),
        0b101 => box_edge(1, positive),
        0b011 => box_edge(2, positive),
        _ => box_vertex(positive),
    }
}

/// Capsule feature for the segment parameter `s`: an end, or the segment itself.
#[inline]
pub(crate) fn capsule_at(s: f32) -> u16 {
    if s <= 0.0 {
        vertex(0)
    } else if s >= 1.0 {
        vertex(1)
    } else {
        edge(0)
    }
}
