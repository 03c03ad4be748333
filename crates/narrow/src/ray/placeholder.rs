// PLACEHOLDER: replaced by the ray work before landing.
use super::{Ray, RayCast, RayHit};
use crate::{Aabb, Capsule, Kdop, Obb, Sphere};

macro_rules! todo_ray {
    ($($t:ty),*) => {$(
        impl RayCast for $t {
            fn ray_cast(&self, _ray: &Ray, _max_t: f32) -> Option<RayHit> {
                unimplemented!("ray cast")
            }
        }
    )*};
}
todo_ray!(Sphere, Aabb, Obb, Capsule);
impl<const K: usize> RayCast for Kdop<K> {
    fn ray_cast(&self, _ray: &Ray, _max_t: f32) -> Option<RayHit> {
        unimplemented!("ray cast")
    }
}
