//! Scenes: what a simulation run contains, read from RON.
//!
//! A [`Scene`] names its bodies (directly or through [`Generator`]s), the broad phase, the
//! time step, and the [`Effect`]s it needs. Nothing is implied: a scene without effects
//! only detects collisions. [`Scene::load`] parses and [`Scene::resolve`] validates and
//! expands generators into [`BodyDesc`]s; both return a [`SceneError`] that says where and
//! what, never panic. The format is documented in `crates/sim/SCENES.md`.

mod complex;
mod error;
mod generate;
mod mass;

pub(crate) use complex::{
    build as build_complex, half_extents_about_origin as complex_half_extents, stand_in,
    BuiltComplex, Complex,
};
pub use complex::{
    ChildDesc, HeightSource, MeshSource, MAX_GENERATED_SAMPLES, MAX_GENERATED_TRIANGLES,
};

pub use error::{BodyError, GeneratorError, SceneError};
pub use mass::MassProperties;
pub use mass::MAX_SIZE;
pub(crate) use mass::{
    check_body, check_friction, check_restitution, check_rolling_resistance,
    dynamic_mass as dynamic_mass_of,
};

use crate::filter::CollisionGroups;
use crate::pipeline::Effects;
use crate::WorldConfig;
use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The largest scene file [`Scene::load`] reads: 64 MiB, some 400,000 listed bodies.
pub const MAX_SCENE_BYTES: u64 = 64 * 1024 * 1024;

/// A whole simulation scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// A label for reports.
    #[serde(default)]
    pub name: String,
    /// Time step of one `World::step`, seconds (> 0).
    pub dt: f32,
    /// Solver substeps per step (>= 1): the step is integrated in `substeps` parts with
    /// the contacts found once per step.
    #[serde(default = "one")]
    pub substeps: u32,
    /// Solver iterations per substep (>= 1).
    #[serde(default = "one")]
    pub iterations: u32,
    /// How many steps `impact run` takes unless told otherwise.
    pub steps: u32,
    /// The broad phase that finds candidate pairs.
    pub broad_phase: BroadPhaseKind,
    /// Speculative contact margin, metres (>= 0): pairs closer than this get contact
    /// points before they touch, which keeps resting contacts from flickering.
    #[serde(default = "default_margin")]
    pub margin: f32,
    /// How far, metres, two touching bodies may move relative to each other before
    /// their manifold is computed again instead of recycled (default 0.05, capped at a
    /// twentieth of the smaller body; 0: every step). See
    /// [`crate::WorldConfig::recycle_distance`].
    #[serde(default = "default_recycle_distance")]
    pub recycle_distance: f32,
    /// Reduce contact manifolds to 4 points before solving (default `true`; see
    /// [`crate::WorldConfig::reduce_contacts`]). Written only when `false`.
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub reduce_contacts: bool,
    /// The effects this scene needs; each one adds its stage (or its term) to the
    /// pipeline. Empty: detection only.
    #[serde(default)]
    pub effects: Vec<Effect>,
    /// Bodies listed one by one.
    #[serde(default)]
    pub bodies: Vec<BodyDesc>,
    /// Bodies made in bulk (appended after `bodies`, in order).
    #[serde(default)]
    pub generators: Vec<Generator>,
}

fn one() -> u32 {
    1
}

fn yes() -> bool {
    true
}

fn is_true(b: &bool) -> bool {
    *b
}

fn default_margin() -> f32 {
    0.02
}

fn default_recycle_distance() -> f32 {
    0.05
}

/// Which broad phase a world uses.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum BroadPhaseKind {
    /// All pairs, O(n²): the oracle.
    BruteForce,
    /// Sorted endpoints on the axis of largest variance.
    SweepAndPrune,
    /// A spatial hash with cubic cells of this size (metres, > 0).
    UniformGrid(f32),
    /// A dynamic AABB tree.
    DynamicBvh,
}

/// An effect the scene needs. Each names the stage (or solver term) it brings in.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Effect {
    /// Uniform acceleration, m/s² (brings in the integrate-velocities stage).
    Gravity(Vec3),
    /// Contacts push bodies apart (brings in the solve-contacts stage).
    Contact(#[serde(default)] ContactParams),
    /// Coulomb friction with this coefficient (>= 0); needs `Contact`.
    Friction(f32),
    /// Bounce with this coefficient of restitution in [0, 1]; needs `Contact`.
    Restitution(f32),
    /// Rolling resistance with this coefficient (>= 0; needs `Contact`): at each contact
    /// an angular impulse opposes the bodies' relative rolling, up to the coefficient
    /// times the normal impulse times the larger rolling radius of the two (a sphere's
    /// or capsule's radius; boxes, k-DOPs and planes have none), as Box2D v3's
    /// `rollingResistance`. A ball rolling at `v` on flat ground stops within
    /// `7 v² / (10 c g)`.
    RollingResistance(f32),
    /// Islands of slow bodies stop being simulated (brings in the sleep stage).
    Sleeping(#[serde(default)] SleepParams),
    /// Velocity damping (brings in the integrate-velocities stage).
    Damping(#[serde(default)] DampingParams),
    /// Continuous collision: fast bodies stop at their first time of impact instead of
    /// passing through thin ones (brings in the continuous stage).
    Continuous(#[serde(default)] ContinuousParams),
}

/// When a body's motion is swept (see `docs/continuous.md`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ContinuousParams {
    /// A dynamic body is swept when its motion in one step (the travel of its centre
    /// plus its turn times its reach) exceeds this fraction of its smallest size (the
    /// diameter of a ball, the thickness of a box or capsule). Bullets are always swept.
    pub threshold: f32,
}

impl Default for ContinuousParams {
    fn default() -> Self {
        ContinuousParams { threshold: 0.5 }
    }
}

/// Soft-contact tuning (see the solver module for what each does).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ContactParams {
    /// Stiffness of the soft contact, Hz; capped at a quarter of the substep rate.
    pub hertz: f32,
    /// Damping ratio of the soft contact (10 = heavily overdamped, no bounce).
    pub damping_ratio: f32,
    /// Fastest speed at which overlap is pushed out, m/s.
    pub push_out: f32,
    /// Penetration allowed at rest, metres; keeps resting contacts alive.
    pub slop: f32,
}

impl Default for ContactParams {
    fn default() -> Self {
        ContactParams {
            hertz: 30.0,
            damping_ratio: 10.0,
            push_out: 3.0,
            slop: 0.0,
        }
    }
}

/// When bodies fall asleep.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SleepParams {
    /// Speed below which a body counts as resting, m/s.
    pub linear: f32,
    /// Angular speed below which a body counts as resting, rad/s.
    pub angular: f32,
    /// How long a whole island must rest before it sleeps, seconds.
    pub time: f32,
}

impl Default for SleepParams {
    fn default() -> Self {
        SleepParams {
            linear: 0.05,
            angular: 0.05,
            time: 0.5,
        }
    }
}

/// Exponential velocity damping rates, 1/s.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DampingParams {
    /// Linear damping rate.
    pub linear: f32,
    /// Angular damping rate.
    pub angular: f32,
}

/// A body's shape in its local frame (the body origin is its centre of mass).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ShapeDesc {
    /// A ball of this radius.
    Sphere {
        /// Radius (> 0).
        radius: f32,
    },
    /// A capsule along the local y axis.
    Capsule {
        /// Half the length of the core segment (>= 0).
        half_height: f32,
        /// Radius (> 0).
        radius: f32,
    },
    /// A box `[-half_extents, half_extents]`.
    Box {
        /// Half size per axis (> 0).
        half_extents: Vec3,
    },
    /// A k-DOP given by its slabs `[min_0, max_0, min_1, max_1, ...]` along the fixed axes
    /// of `impact_narrow::Kdop` (k = 6, 14, 18 or 26 values).
    Kdop {
        /// The slab bounds; the length is k.
        slabs: Vec<f32>,
    },
    /// The half-space `normal · p <= offset` in world space; static bodies only.
    Plane {
        /// Outward normal (normalised on load; must not be zero).
        normal: Vec3,
        /// Offset along the normal.
        offset: f32,
    },
    /// A triangle mesh in the body frame, with its hierarchy and edge adjacency built
    /// once at load; static bodies only.
    TriMesh {
        /// Where the triangles come from.
        mesh: MeshSource,
    },
    /// A grid of heights, y up, the corner sample at the body origin, rows along z and
    /// columns along x; static bodies only.
    HeightField {
        /// Distance between neighbouring samples, metres (> 0).
        cell_size: f32,
        /// The heights.
        heights: HeightSource,
    },
    /// A body of 2 or more primitive children (sphere, capsule, box, k-DOP) at poses in
    /// the compound's frame; dynamic, kinematic or static. Its mass, centre of mass and
    /// inertia are the children's combined exactly (each child a uniform solid of the
    /// body's density); the body's `position` and `rotation` place the compound's
    /// frame, and the body's pose is then that of its centre of mass and principal axes.
    Compound {
        /// The children.
        children: Vec<ChildDesc>,
    },
}

impl ShapeDesc {
    /// The variant's name, for error messages.
    pub fn kind_name(&self) -> &'static str {
        match self {
            ShapeDesc::Sphere { .. } => "Sphere",
            ShapeDesc::Capsule { .. } => "Capsule",
            ShapeDesc::Box { .. } => "Box",
            ShapeDesc::Kdop { .. } => "Kdop",
            ShapeDesc::Plane { .. } => "Plane",
            ShapeDesc::TriMesh { .. } => "TriMesh",
            ShapeDesc::HeightField { .. } => "HeightField",
            ShapeDesc::Compound { .. } => "Compound",
        }
    }

    /// Whether only static bodies may have this shape (planes, meshes, heightfields).
    pub fn is_static_only(&self) -> bool {
        matches!(
            self,
            ShapeDesc::Plane { .. } | ShapeDesc::TriMesh { .. } | ShapeDesc::HeightField { .. }
        )
    }
}

/// Whether a body moves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum BodyKind {
    /// Moves under velocities, effects and contacts.
    #[default]
    Dynamic,
    /// Never moves; infinite mass.
    Static,
    /// Moves by its velocity (or towards a target pose set each step), whatever touches
    /// it; infinite mass, no gravity or damping. What rests on it is carried.
    Kinematic,
}

/// How a dynamic body's mass is given.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum MassDesc {
    /// kg/m³, times the shape's volume.
    Density(f32),
    /// kg, inertia from the shape as if uniform.
    Mass(f32),
}

impl Default for MassDesc {
    fn default() -> Self {
        MassDesc::Density(1.0)
    }
}

/// One body (written `Body(...)` in RON).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Body", deny_unknown_fields)]
pub struct BodyDesc {
    /// Optional label, used in error messages.
    #[serde(default)]
    pub name: Option<String>,
    /// The shape, in the body frame.
    pub shape: ShapeDesc,
    /// Centre of mass in world space.
    #[serde(default)]
    pub position: Vec3,
    /// Orientation, a unit quaternion `(x, y, z, w)`.
    #[serde(default = "identity")]
    pub rotation: Quat,
    /// Linear velocity, m/s.
    #[serde(default)]
    pub velocity: Vec3,
    /// Angular velocity in world space, rad/s.
    #[serde(default)]
    pub angular_velocity: Vec3,
    /// Dynamic (default), static or kinematic.
    #[serde(default)]
    pub kind: BodyKind,
    /// Mass or density (used while the body is dynamic).
    #[serde(default)]
    pub mass: MassDesc,
    /// A sensor reports overlaps as contact events and takes no part in the solver.
    #[serde(default, skip_serializing_if = "is_false")]
    pub sensor: bool,
    /// Friction coefficient (finite, >= 0) in place of the `Friction` effect's; combined
    /// with the other body's as `sqrt(a b)`. Friction acts only with that effect on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<f32>,
    /// Restitution in [0, 1] in place of the `Restitution` effect's; a pair bounces with
    /// the larger of its two. Bounce happens only with that effect on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub restitution: Option<f32>,
    /// Rolling resistance (finite, >= 0) in place of the `RollingResistance` effect's; a
    /// pair takes the larger of its two (as Box2D). It acts only with that effect on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rolling_resistance: Option<f32>,
    /// Which bodies this one may touch (default: every body).
    #[serde(default, skip_serializing_if = "is_all")]
    pub groups: CollisionGroups,
    /// The user's datum (an entity id, an index), never read by the engine.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub user_data: u64,
    /// With the `Continuous` effect, sweep this body against dynamic bodies too (not
    /// only static ones), whatever its speed. Written only when `true`.
    #[serde(default, skip_serializing_if = "is_false")]
    pub bullet: bool,
}

fn is_false(b: &bool) -> bool {
    !*b
}

fn is_all(g: &CollisionGroups) -> bool {
    *g == CollisionGroups::ALL
}

fn is_zero(x: &u64) -> bool {
    *x == 0
}

impl BodyDesc {
    /// A dynamic body of `shape` at `position`, with the scene defaults: unrotated, at
    /// rest, density 1. Set the other fields directly.
    ///
    /// ```
    /// use impact_sim::scene::{BodyDesc, BodyKind, ShapeDesc};
    /// let ball = BodyDesc::new(ShapeDesc::Sphere { radius: 0.5 }, glam::Vec3::Y);
    /// assert_eq!(ball.kind, BodyKind::Dynamic);
    /// ```
    pub fn new(shape: ShapeDesc, position: Vec3) -> BodyDesc {
        BodyDesc {
            name: None,
            shape,
            position,
            rotation: Quat::IDENTITY,
            velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
            kind: BodyKind::Dynamic,
            mass: MassDesc::default(),
            sensor: false,
            friction: None,
            restitution: None,
            rolling_resistance: None,
            groups: CollisionGroups::ALL,
            user_data: 0,
            bullet: false,
        }
    }
}

fn identity() -> Quat {
    Quat::IDENTITY
}

/// What every generated body shares (written `Body(...)` in RON, like a body without a
/// position).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Body", deny_unknown_fields)]
pub struct Template {
    /// The shape of every body.
    pub shape: ShapeDesc,
    /// Mass or density of every body.
    #[serde(default)]
    pub mass: MassDesc,
    /// Dynamic (default) or static.
    #[serde(default)]
    pub kind: BodyKind,
    /// Orientation of every body (unless the generator randomises it).
    #[serde(default = "identity")]
    pub rotation: Quat,
    /// Initial velocity of every body.
    #[serde(default)]
    pub velocity: Vec3,
}

/// Bodies made in bulk, so stress scenes stay short files.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Generator {
    /// `counts.x × counts.y × counts.z` bodies, the first centred at `origin`, `spacing`
    /// apart (x fastest, then z, then y: layer by layer upwards).
    Grid {
        /// The bodies.
        body: Template,
        /// First body's centre.
        origin: Vec3,
        /// Bodies per axis.
        counts: [u32; 3],
        /// Centre-to-centre distance per axis.
        spacing: Vec3,
    },
    /// `count` bodies at uniformly random centres in the box `[min, max]`, from a seeded
    /// generator (the same seed gives the same scene on every machine).
    Rain {
        /// The bodies.
        body: Template,
        /// How many.
        count: u32,
        /// Lowest corner of the region of centres.
        min: Vec3,
        /// Highest corner.
        max: Vec3,
        /// Seed of the random sequence.
        seed: u64,
        /// Whether each body gets a random orientation.
        #[serde(default)]
        random_rotation: bool,
    },
    /// A 2D pyramid in the x–y plane: `base` bodies on the bottom row, one fewer per row,
    /// each row shifted by half a body; bodies touch (cell = twice the shape's half
    /// extents plus `gap`). `origin` is the centre of the bottom row's lowest face.
    Pyramid {
        /// The bodies.
        body: Template,
        /// Bodies on the bottom row.
        base: u32,
        /// Centre of the bottom of the pyramid.
        origin: Vec3,
        /// Extra space between neighbours, metres (>= 0).
        #[serde(default)]
        gap: f32,
    },
    /// `count` bodies stacked along +y from `origin` (the lowest face's centre), `gap`
    /// apart.
    Column {
        /// The bodies.
        body: Template,
        /// How many.
        count: u32,
        /// Centre of the lowest face of the column.
        origin: Vec3,
        /// Space between neighbours, metres (>= 0).
        #[serde(default)]
        gap: f32,
    },
    /// A heap of `count` mixed bodies (spheres, capsules and boxes in turn at random),
    /// each of a random size and density and randomly turned, placed in cells
    /// `columns[0] × columns[1]` to a layer, layer by layer upwards from `origin` (the
    /// centre of the lowest layer's bottom), so that none overlaps another before they
    /// fall. A cell is as wide as the largest body can be across (`size.1 · √3`).
    Heap {
        /// How many bodies.
        count: u32,
        /// Centre of the bottom of the lowest layer.
        origin: Vec3,
        /// Cells per layer along x and z (each >= 1).
        columns: [u32; 2],
        /// Smallest and largest size, metres (0 < min <= max): a sphere's diameter, a
        /// capsule's whole length (its diameter is half of it), a box's longest edge
        /// (the other two are 0.5 to 1 times it).
        size: (f32, f32),
        /// Smallest and largest density, kg/m³ (0 < min <= max), drawn uniformly.
        density: (f32, f32),
        /// Seed of the random sequence.
        seed: u64,
    },
}

impl Scene {
    /// Parses a scene from RON text; `file` names it in error messages.
    ///
    /// ```
    /// use impact_sim::scene::Scene;
    /// let scene = Scene::from_ron_str(
    ///     "Scene(dt: 0.01, steps: 10, broad_phase: BruteForce)",
    ///     "inline",
    /// ).unwrap();
    /// assert!(scene.effects.is_empty()); // detection only
    /// let err = Scene::from_ron_str("Scene(dt: 0.01, steps: -1)", "inline").unwrap_err();
    /// assert!(err.to_string().starts_with("inline:1:"));
    /// ```
    pub fn from_ron_str(text: &str, file: &str) -> Result<Scene, SceneError> {
        // Newtype variants take their struct's fields directly: `Contact(hertz: 60.0)`,
        // and `Contact()` for all defaults; optional values are written bare
        // (`friction: 0.5`, `Some(0.5)` also reads).
        let options = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES)
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
        options.from_str(text).map_err(|e| SceneError::Parse {
            file: file.to_owned(),
            line: e.position.line,
            column: e.position.col,
            message: e.code.to_string(),
        })
    }

    /// Reads and parses a scene file. Files larger than [`MAX_SCENE_BYTES`] are refused
    /// (an [`SceneError::Io`] saying so) without being read past that size.
    pub fn load(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        use std::io::Read;
        let path = path.as_ref();
        let file = path.display().to_string();
        let io = |message: String| SceneError::Io {
            file: file.clone(),
            message,
        };
        let mut text = String::new();
        // `take` bounds what is read even where the length is unknown (a pipe, /dev/zero).
        std::fs::File::open(path)
            .and_then(|f| f.take(MAX_SCENE_BYTES + 1).read_to_string(&mut text))
            .map_err(|e| io(e.to_string()))?;
        if text.len() as u64 > MAX_SCENE_BYTES {
            return Err(io(format!(
                "the file is larger than {MAX_SCENE_BYTES} bytes, the most a scene may have (list bodies in bulk with generators)"
            )));
        }
        let mut scene = Scene::from_ron_str(&text, &file)?;
        if let Some(dir) = path.parent() {
            scene.resolve_paths(dir);
        }
        Ok(scene)
    }

    /// Joins every relative OBJ path of the scene's meshes to `dir` (the scene file's
    /// folder), so that the scene names its files wherever it is run from.
    pub fn resolve_paths(&mut self, dir: &Path) {
        let fix = |shape: &mut ShapeDesc| {
            if let ShapeDesc::TriMesh {
                mesh: MeshSource::Obj { path, .. },
            } = shape
            {
                if Path::new(path.as_str()).is_relative() {
                    *path = dir.join(path.as_str()).display().to_string();
                }
            }
        };
        for body in &mut self.bodies {
            fix(&mut body.shape);
        }
        for generator in &mut self.generators {
            match generator {
                Generator::Grid { body, .. }
                | Generator::Rain { body, .. }
                | Generator::Pyramid { body, .. }
                | Generator::Column { body, .. } => fix(&mut body.shape),
                Generator::Heap { .. } => {}
            }
        }
    }

    /// The scene as RON text (what [`Scene::from_ron_str`] reads back).
    pub fn to_ron_string(&self) -> String {
        let config = ron::ser::PrettyConfig::new()
            .struct_names(true)
            .extensions(ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES);
        // A scene is plain data (no maps with non-string keys, no non-finite floats that
        // RON could not write), so serialising cannot fail.
        ron::ser::to_string_pretty(self, config).unwrap_or_default()
    }

    /// Checks the scene's parameters and every body, expanding generators, in order:
    /// listed bodies first, then each generator's bodies.
    pub fn resolve(&self) -> Result<Vec<BodyDesc>, SceneError> {
        self.check_parameters()?;
        let mut out = Vec::with_capacity(self.bodies.len());
        for (i, body) in self.bodies.iter().enumerate() {
            let label = match &body.name {
                Some(name) => format!("body {i} ({name:?})"),
                None => format!("body {i}"),
            };
            mass::check_body(body).map_err(|error| SceneError::Body { body: label, error })?;
            out.push(body.clone());
        }
        for (g, generator) in self.generators.iter().enumerate() {
            let first = out.len();
            generate::expand(generator, &mut out).map_err(|error| SceneError::Generator {
                generator: format!("generator {g} ({})", generate::kind_name(generator)),
                error,
            })?;
            for (k, body) in out[first..].iter().enumerate() {
                mass::check_body(body).map_err(|error| SceneError::Body {
                    body: format!(
                        "generator {g} ({}) body {k}",
                        generate::kind_name(generator)
                    ),
                    error,
                })?;
            }
        }
        Ok(out)
    }

    /// The world configuration the scene describes (not yet validated; see
    /// [`WorldConfig::validate`]).
    pub fn config(&self) -> WorldConfig {
        let effects = Effects::from_list(&self.effects);
        WorldConfig {
            dt: self.dt,
            substeps: self.substeps,
            iterations: self.iterations,
            margin: self.margin,
            // Detection alone reports exact manifolds; recycling is for the solver.
            recycle_distance: if effects.contact.is_some() {
                self.recycle_distance
            } else {
                0.0
            },
            broad_phase: self.broad_phase,
            effects,
            reduce_contacts: self.reduce_contacts,
        }
    }

    fn check_parameters(&self) -> Result<(), SceneError> {
        // The recycle distance is checked as given, even where detection alone ignores it.
        let config = WorldConfig {
            recycle_distance: self.recycle_distance,
            ..self.config()
        };
        config.validate().map_err(SceneError::Config)
    }
}
