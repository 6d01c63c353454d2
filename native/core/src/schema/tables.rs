//! The field tables: what each object of a recipe and a painting holds, and what each
//! value must be.

use crate::limits::{MAX_CANVAS_SIDE, MAX_SIZE};

/// What a value must be.
#[derive(Clone, Copy)]
pub(crate) enum Kind {
    /// A whole number in lo..=hi. A float without a fraction counts (512.0 is read as 512).
    Whole {
        lo: u32,
        hi: u32,
    },
    /// Any number: its range is `validate`'s to check.
    Number,
    /// Exactly `n` numbers, named for the message ("red, green, blue").
    Numbers {
        n: usize,
        names: &'static str,
    },
    /// Exactly `n` of `item`, called `plural` ("points").
    Several {
        n: usize,
        item: &'static Kind,
        plural: &'static str,
    },
    Bool,
    /// A file path, as text.
    Path,
    /// One of these words.
    Word(&'static [&'static str]),
    /// `"adaptive"` or a whole number of sub-samples per axis.
    Samples,
    /// A list of `item`, called `plural` ("lights"); how long it may be is `validate`'s.
    List {
        item: &'static Kind,
        plural: &'static str,
    },
    Object(&'static Object),
    /// An object with exactly one of `object`'s fields; `choices` says what each holds.
    OneOf {
        object: &'static Object,
        choices: &'static str,
    },
    /// An object whose `type` word chooses its fields; `what` names it ("a shape").
    Tagged {
        variants: &'static [(&'static str, &'static Object)],
        what: &'static str,
    },
    /// `kind`, or null for its default.
    Optional(&'static Kind),
}

pub(crate) struct Field {
    pub(super) name: &'static str,
    pub(super) kind: Kind,
    /// Whether the field has no default, so must be given.
    pub(super) required: bool,
    /// Whether the type holds it. One that does not (a recipe's version, which its fields
    /// decide when it is written) is checked, then taken out before serde reads the object.
    pub(super) kept: bool,
}

pub(crate) struct Object {
    /// The object in a sentence: "the material", "a circle".
    pub(super) what: &'static str,
    pub(super) fields: &'static [Field],
}

const fn field(name: &'static str, kind: Kind) -> Field {
    Field { name, kind, required: false, kept: true }
}

const fn required(name: &'static str, kind: Kind) -> Field {
    Field { name, kind, required: true, kept: true }
}

const fn checked_only(name: &'static str, kind: Kind) -> Field {
    Field { name, kind, required: false, kept: false }
}

const COLOUR: Kind = Kind::Numbers { n: 3, names: "red, green, blue" };
const OPTIONAL_COLOUR: Kind = Kind::Optional(&COLOUR);
const CANVAS_POINT: Kind = Kind::Numbers { n: 2, names: "x, y in canvas pixels" };
const SIDE: Kind = Kind::Whole { lo: 1, hi: MAX_CANVAS_SIDE };

static MATERIAL: Object = Object {
    what: "the material",
    fields: &[
        field("ka", Kind::Number),
        field("kd", Kind::Number),
        field("ks", Kind::Number),
        field("shininess", Kind::Number),
        field("ambient", COLOUR),
        field("diffuse", COLOUR),
        field("specular", COLOUR),
    ],
};

static LIGHT: Object = Object {
    what: "a light",
    fields: &[
        field("type", Kind::Word(&["directional", "point"])),
        field("direction", Kind::Optional(&Kind::Numbers { n: 3, names: "x, y, z towards the light" })),
        field("position", Kind::Optional(&Kind::Numbers { n: 3, names: "x, y, z" })),
        field("falloff", Kind::Optional(&Kind::Word(&["none", "inverse_square"]))),
        field("color", COLOUR),
        field("intensity", Kind::Number),
    ],
};

static POINT: Object = Object {
    what: "a point",
    fields: &[
        required("position", CANVAS_POINT),
        field("size", Kind::Number),
        field("color", COLOUR),
        field("round", Kind::Bool),
        field("opacity", Kind::Number),
    ],
};

static TRIANGLE: Object = Object {
    what: "a triangle",
    fields: &[
        required("points", Kind::Several { n: 3, item: &CANVAS_POINT, plural: "points" }),
        field("colors", Kind::Several { n: 3, item: &COLOUR, plural: "colours" }),
        field("opacity", Kind::Number),
    ],
};

static CIRCLE: Object = Object {
    what: "a circle",
    fields: &[
        required("center", CANVAS_POINT),
        field("radius", Kind::Number),
        field("color", COLOUR),
        field("edge_color", OPTIONAL_COLOUR),
        field("softness", Kind::Number),
        field("opacity", Kind::Number),
    ],
};

static SPHERE_CIRCLE: Object = Object {
    what: "a sphere circle",
    fields: &[
        field("longitude", Kind::Number),
        field("latitude", Kind::Number),
        field("angular_radius", Kind::Number),
        field("color", COLOUR),
        field("edge_color", OPTIONAL_COLOUR),
        field("softness", Kind::Number),
        field("opacity", Kind::Number),
    ],
};

static PAINT: Object = Object {
    what: "a painting",
    fields: &[
        field("width", SIDE),
        field("height", SIDE),
        field("background", COLOUR),
        field("interpolation", Kind::Word(&["srgb", "linear"])),
        field("image", Kind::Optional(&Kind::Path)),
        field(
            "shapes",
            Kind::List {
                item: &Kind::Tagged {
                    variants: &[
                        ("point", &POINT),
                        ("triangle", &TRIANGLE),
                        ("circle", &CIRCLE),
                        ("sphere_circle", &SPHERE_CIRCLE),
                    ],
                    what: "a shape",
                },
                plural: "shapes",
            },
        ),
    ],
};

/// A painting: the document `paint` takes, and a recipe's `texture.paint`.
pub(crate) const PAINTING: Kind = Kind::Object(&PAINT);

static RECIPE_FIELDS: Object = Object {
    what: "the recipe",
    fields: &[
        checked_only("version", Kind::Whole { lo: 0, hi: u32::MAX }),
        field("size", Kind::Whole { lo: 1, hi: MAX_SIZE }),
        field("samples", Kind::Samples),
        field("rotation", Kind::Numbers { n: 3, names: "degrees about X, Y, Z" }),
        field("flip", Kind::Bool),
        field(
            "texture",
            Kind::Optional(&Kind::OneOf {
                object: &Object { what: "a texture", fields: &[field("image", Kind::Path), field("paint", PAINTING)] },
                choices: "\"image\" (a file path) or \"paint\" (a painting)",
            }),
        ),
        field("material", Kind::Object(&MATERIAL)),
        field("ambient_light", COLOUR),
        field("lights", Kind::List { item: &Kind::Object(&LIGHT), plural: "lights" }),
        field("environment", Kind::Optional(&Kind::Object(&ENVIRONMENT))),
    ],
};

static ENVIRONMENT: Object = Object {
    what: "an environment",
    fields: &[
        field("image", Kind::Optional(&Kind::Path)),
        field("world", Kind::Optional(&Kind::Path)),
        field("strength", Kind::Number),
        field("rotation", Kind::Numbers { n: 3, names: "degrees about X, Y, Z" }),
    ],
};

pub(crate) const RECIPE: Kind = Kind::Object(&RECIPE_FIELDS);
