//! Boolean overlap tests between every pair of volumes. Closed sets: touching counts.
//!
//! One file per unordered pair; each implements [`Overlaps`] for one order and the
//! [`symmetric!`] macro adds the other, so `a.overlaps(&b) == b.overlaps(&a)` by
//! construction.

mod aabb_aabb;
mod aabb_capsule;
mod aabb_kdop;
mod aabb_obb;
mod capsule_capsule;
mod capsule_kdop;
mod kdop_kdop;
mod obb_capsule;
mod obb_kdop;
mod obb_obb;
mod shape;
mod sphere_aabb;
mod sphere_capsule;
mod sphere_kdop;
mod sphere_obb;
mod sphere_sphere;

pub use shape::{placed_volume, shapes_overlap};

/// `self ∩ other ≠ ∅`, both closed.
pub trait Overlaps<Rhs: ?Sized> {
    /// Whether the two closed volumes share at least one point.
    fn overlaps(&self, other: &Rhs) -> bool;
}

/// The two volumes of a same-kind pair in one fixed order (by the bits of their
/// numbers), for tests that round differently with their arguments swapped: evaluated
/// in this order, the verdict is the same for both orders (a fuzzer found capsule pairs
/// at 10¹² m whose segment distance straddled the radius sum).
#[inline]
pub(crate) fn canonical<'a, T, const N: usize>(
    a: &'a T,
    b: &'a T,
    numbers: impl Fn(&T) -> [f32; N],
) -> (&'a T, &'a T) {
    let (ka, kb) = (numbers(a).map(f32::to_bits), numbers(b).map(f32::to_bits));
    if ka <= kb {
        (a, b)
    } else {
        (b, a)
    }
}

/// Implements `Overlaps<A> for B` from an existing `Overlaps<B> for A`.
macro_rules! symmetric {
    ($a:ty, $b:ty) => {
        impl $crate::overlap::Overlaps<$a> for $b {
            #[inline]
            fn overlaps(&self, other: &$a) -> bool {
                $crate::overlap::Overlaps::<$b>::overlaps(other, self)
            }
        }
    };
    (const $k:ident: $a:ty, $b:ty) => {
        impl<const $k: usize> $crate::overlap::Overlaps<$a> for $b {
            #[inline]
            fn overlaps(&self, other: &$a) -> bool {
                $crate::overlap::Overlaps::<$b>::overlaps(other, self)
            }
        }
    };
}
pub(crate) use symmetric;
