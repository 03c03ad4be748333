use super::MassDesc;
use crate::WorldError;
use glam::{Quat, Vec3};
use impact_narrow::ShapeError;

/// Why a scene could not be loaded.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{file}: {message}")]
    Io {
        /// The file.
        file: String,
        /// The operating system's reason.
        message: String,
    },
    /// The text is not a valid scene.
    #[error("{file}:{line}:{column}: {message}")]
    Parse {
        /// The file (or the label given for inline text).
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What was expected there.
        message: String,
    },
    /// A scene-wide value (time step, counts, margin, an effect's parameter) is out of
    /// range: the world's configuration error, naming the field.
    #[error("scene: {0}")]
    Config(#[source] WorldError),
    /// A body (listed, or made by a generator) has an invalid value.
    #[error("{body}: {error}")]
    Body {
        /// Which body: its index and name, or its generator and index there.
        body: String,
        /// What is wrong.
        #[source]
        error: BodyError,
    },
    /// A generator's own parameters are out of range.
    #[error("{generator}: {error}")]
    Generator {
        /// Which generator: its index and kind.
        generator: String,
        /// What is wrong.
        #[source]
        error: GeneratorError,
    },
}

/// Why a body description was rejected, by [`Scene::resolve`](super::Scene::resolve) or
/// [`World::add_body`](crate::World::add_body). Each variant names the field and the
/// value that failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BodyError {
    /// A radius or half extent is zero, negative or not finite.
    #[error("{field} must be positive and finite (got {value})")]
    NotPositive {
        /// The field (e.g. `"sphere radius"`, `"box half extent y"`).
        field: &'static str,
        /// Its value.
        value: f32,
    },
    /// A length that may be zero is negative or not finite.
    #[error("{field} must be finite and >= 0 (got {value})")]
    Negative {
        /// The field (`"capsule half_height"`).
        field: &'static str,
        /// Its value.
        value: f32,
    },
    /// A vector field has a NaN or infinite component.
    #[error("{field} must be finite (got {value})")]
    NonFinite {
        /// The field (`"position"`, `"velocity"`, `"angular_velocity"`,
        /// `"plane normal"`).
        field: &'static str,
        /// Its value.
        value: Vec3,
    },
    /// The plane's offset is NaN or infinite.
    #[error("plane offset must be finite (got {value})")]
    PlaneOffset {
        /// The offset.
        value: f32,
    },
    /// The plane's normal is (nearly) zero: it has no direction to normalise.
    #[error("plane normal must not be zero (got {value})")]
    ZeroPlaneNormal {
        /// The normal.
        value: Vec3,
    },
    /// A k-DOP's slab list is not 6, 14, 18 or 26 values long.
    #[error("a k-DOP needs 6, 14, 18 or 26 slab values (got {count})")]
    KdopSlabCount {
        /// Values given.
        count: usize,
    },
    /// A k-DOP slab is not finite or has `min >= max`.
    #[error("k-DOP slab {slab} must be finite with min < max (got {min} .. {max})")]
    KdopSlab {
        /// Slab index (values `2 slab` and `2 slab + 1`).
        slab: usize,
        /// Its lower bound.
        min: f32,
        /// Its upper bound.
        max: f32,
    },
    /// A face slab of a k-DOP does not contain the body origin, its centre of mass.
    #[error(
        "k-DOP face slab {axis} must contain the body origin (its centre of mass) (got {min} .. {max})"
    )]
    KdopOffCentre {
        /// The axis (0, 1, 2 for x, y, z).
        axis: usize,
        /// The slab's lower bound.
        min: f32,
        /// The slab's upper bound.
        max: f32,
    },
    /// The k-DOP's slabs bound no volume.
    #[error("the k-DOP's slabs enclose no volume")]
    KdopEmpty,
    /// The rotation is not a (nearly) unit quaternion, or not finite.
    #[error("rotation {value}: {source}")]
    Rotation {
        /// The rotation as given.
        value: Quat,
        /// Why the pose rejected it.
        source: ShapeError,
    },
    /// The narrow phase rejected a value of the shape. The checks above reject every
    /// such value first; this carries the narrow phase's own reason should they ever
    /// fall behind its rules.
    #[error(transparent)]
    Shape(#[from] ShapeError),
    /// A static body has a non-zero velocity.
    #[error("a static body cannot have a velocity (got velocity {velocity}, angular_velocity {angular_velocity})")]
    StaticMotion {
        /// Its linear velocity.
        velocity: Vec3,
        /// Its angular velocity.
        angular_velocity: Vec3,
    },
    /// A plane was made dynamic or kinematic.
    #[error("a plane must be static")]
    DynamicPlane,
    /// A triangle mesh or heightfield was made dynamic or kinematic.
    #[error("a {shape} must be static (its body cannot move)")]
    StaticOnly {
        /// `"TriMesh"` or `"HeightField"`.
        shape: &'static str,
    },
    /// A `TriMesh`'s source gave no valid mesh (a missing or malformed OBJ file, a
    /// generator's parameters out of range, a non-finite vertex).
    #[error("TriMesh mesh: {error}")]
    MeshSource {
        /// The mesh's reason, naming the file where there is one.
        #[source]
        error: impact_accel::MeshError,
    },
    /// A `HeightField`'s heights or cell size are not valid (too few samples, a count
    /// that is not rows × columns, a non-finite height, a cell size that is not
    /// positive).
    #[error("HeightField heights: {error}")]
    HeightField {
        /// The heightfield's reason, naming the sample where there is one.
        #[source]
        error: impact_accel::HeightFieldError,
    },
    /// A compound's children do not make a body (fewer than two, or one enclosing
    /// nothing).
    #[error("Compound children: {0}")]
    Compound(#[source] impact_accel::CompoundError),
    /// A compound child is of a kind a compound cannot hold.
    #[error("Compound child {child} is a {kind}; children are Sphere, Capsule, Box or Kdop")]
    CompoundChildKind {
        /// The child's index.
        child: usize,
        /// Its kind.
        kind: &'static str,
    },
    /// A compound child has an invalid value.
    #[error("Compound child {child}: {error}")]
    CompoundChild {
        /// The child's index.
        child: usize,
        /// What is wrong with it.
        #[source]
        error: Box<BodyError>,
    },
    /// A size is beyond [`MAX_SIZE`](super::MAX_SIZE): its products (volume, inertia,
    /// bounds) would overflow `f32` in the first step.
    #[error("{field} must be at most {max} (got {value})")]
    TooLarge {
        /// The field (e.g. `"box half extent x"`).
        field: &'static str,
        /// Its value.
        value: f32,
        /// The largest allowed.
        max: f32,
    },
    /// A friction or rolling resistance coefficient is negative or not finite, or a
    /// restitution is outside [0, 1].
    #[error("{field} must be {expected} (got {value})")]
    Material {
        /// `"friction"`, `"restitution"` or `"rolling_resistance"`.
        field: &'static str,
        /// The range, in words.
        expected: &'static str,
        /// Its value.
        value: f32,
    },
    /// A dynamic body's mass (given, or density times volume) is not positive and finite.
    #[error("a dynamic body needs a positive finite mass (got {mass} from {desc:?})")]
    Mass {
        /// The resulting mass, kg.
        mass: f32,
        /// How it was given.
        desc: MassDesc,
    },
}

/// Why a generator could not expand.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GeneratorError {
    /// It would make more bodies than one generator may.
    #[error("would make {count} bodies (at most {max})")]
    TooMany {
        /// Bodies it would make.
        count: u64,
        /// The most allowed.
        max: u64,
    },
    /// A gap is negative or not finite.
    #[error("gap must be finite and >= 0 (got {value})")]
    Gap {
        /// The gap.
        value: f32,
    },
    /// A grid's origin or spacing is not finite.
    #[error("origin and spacing must be finite (got origin {origin}, spacing {spacing})")]
    Grid {
        /// The grid's origin.
        origin: Vec3,
        /// The grid's spacing.
        spacing: Vec3,
    },
    /// The rain box is not finite or has `min > max` on an axis.
    #[error("rain box must be finite with min <= max (got {min} .. {max})")]
    RainBox {
        /// The box's lower corner.
        min: Vec3,
        /// The box's upper corner.
        max: Vec3,
    },
    /// A heap's size or density range is not finite, not positive, or has `min > max`.
    #[error("{what} range must be finite with 0 < min <= max (got {min} .. {max})")]
    HeapRange {
        /// `"size"` or `"density"`.
        what: &'static str,
        /// The range's lower end.
        min: f32,
        /// The range's upper end.
        max: f32,
    },
    /// A heap's origin is not finite.
    #[error("origin must be finite (got {origin})")]
    HeapOrigin {
        /// The heap's origin.
        origin: Vec3,
    },
    /// A heap has no column along an axis.
    #[error("columns must be at least 1 each (got {columns:?})")]
    HeapColumns {
        /// Columns along x and z.
        columns: [u32; 2],
    },
}
