//! A painting as data (docs/painting.md): a canvas size, a background (colour or image) and an
//! ordered list of shapes. Shapes are retained, so the background can change at any time.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::limits::{MAX_CANVAS_SIDE, MAX_COORDINATE, MAX_SHAPES};
use crate::schema::{self, PAINTING};
use crate::validate::{check_colour, check_each, check_int, check_range, At, ONLY_PATHS_MAY_BE_OS_NAMES};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PaintSpec {
    pub width: u32,
    pub height: u32,
    /// Linear RGB background, under every shape (and ignored where `image` is set).
    pub background: [f64; 3],
    /// The space in which shape colours are interpolated and composited.
    pub interpolation: Interpolation,
    /// An image resampled to the canvas as the background.
    pub image: Option<PathBuf>,
    pub shapes: Vec<Shape>,
}

impl Default for PaintSpec {
    fn default() -> Self {
        PaintSpec {
            width: 1024,
            height: 512,
            background: [0.5; 3],
            interpolation: Interpolation::Srgb,
            image: None,
            shapes: Vec::new(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Interpolation {
    /// In sRGB-encoded values, as a 2D paint program blends (the default).
    Srgb,
    /// In linear light.
    Linear,
}

/// One shape. Positions are canvas pixels from the top-left corner (pixel centres at +0.5);
/// colours are linear RGB; `opacity` scales the shape's alpha.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    /// A dot `size` pixels across: a disc (`round`) or an axis-aligned square.
    Point {
        position: [f64; 2],
        #[serde(default = "default_point_size")]
        size: f64,
        #[serde(default = "white")]
        color: [f64; 3],
        #[serde(default = "yes")]
        round: bool,
        #[serde(default = "one")]
        opacity: f64,
    },
    /// A triangle whose vertex colours are interpolated across it (Gouraud).
    Triangle {
        points: [[f64; 2]; 3],
        #[serde(default = "white3")]
        colors: [[f64; 3]; 3],
        #[serde(default = "one")]
        opacity: f64,
    },
    /// A disc whose colour goes from `color` at the centre to `edge_color` at the radius.
    Circle {
        center: [f64; 2],
        #[serde(default = "default_radius")]
        radius: f64,
        #[serde(default = "white")]
        color: [f64; 3],
        /// Defaults to `color`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        edge_color: Option<[f64; 3]>,
        #[serde(default)]
        softness: f64,
        #[serde(default = "one")]
        opacity: f64,
    },
    /// A true spherical cap: round on the sphere, wherever it is, poles included.
    SphereCircle {
        #[serde(default)]
        longitude: f64,
        #[serde(default)]
        latitude: f64,
        #[serde(default = "default_angular_radius")]
        angular_radius: f64,
        #[serde(default = "white")]
        color: [f64; 3],
        #[serde(default, skip_serializing_if = "Option::is_none")]
        edge_color: Option<[f64; 3]>,
        #[serde(default)]
        softness: f64,
        #[serde(default = "one")]
        opacity: f64,
    },
}

fn default_point_size() -> f64 {
    8.0
}
fn default_radius() -> f64 {
    40.0
}
fn default_angular_radius() -> f64 {
    10.0
}
fn white() -> [f64; 3] {
    [1.0; 3]
}
fn white3() -> [[f64; 3]; 3] {
    [[1.0; 3]; 3]
}
fn one() -> f64 {
    1.0
}
fn yes() -> bool {
    true
}

impl PaintSpec {
    /// Parse and validate a painting given as a JSON value (field paths start at the painting).
    pub fn from_value(value: serde_json::Value) -> Result<PaintSpec> {
        let spec: PaintSpec = schema::parse(value, &PAINTING, "painting")?;
        spec.validate(&At::root(""))?;
        Ok(spec)
    }

    /// Parse and validate a painting written as JSON text; errors say where in the text.
    pub fn from_json(text: &str) -> Result<PaintSpec> {
        schema::parse_text(text, "painting", PaintSpec::from_value)
    }

    /// Give the path field `field` (only `image` is one) an operating-system path that JSON
    /// cannot hold.
    pub fn set_path(&mut self, field: &str, path: PathBuf) -> Result<()> {
        match (field, &mut self.image) {
            ("image", Some(image)) => *image = path,
            _ => return Err(Error::invalid(field, ONLY_PATHS_MAY_BE_OS_NAMES)),
        }
        Ok(())
    }

    /// Check every value; `at` is the painting's own path (`texture.paint` in a recipe).
    pub(crate) fn validate(&self, at: &At) -> Result<()> {
        check_int(&at.field("width"), self.width, 1, MAX_CANVAS_SIDE)?;
        check_int(&at.field("height"), self.height, 1, MAX_CANVAS_SIDE)?;
        check_colour(&at.field("background"), self.background)?;
        if let Some(path) = &self.image {
            if path.as_os_str().is_empty() {
                return Err(at.field("image").invalid("must be a file path, not empty"));
            }
        }
        let shapes = at.field("shapes");
        if self.shapes.len() > MAX_SHAPES {
            return Err(shapes.invalid(format!("at most {MAX_SHAPES} shapes (got {})", self.shapes.len())));
        }
        for (i, shape) in self.shapes.iter().enumerate() {
            shape.validate(&shapes.index(i))?;
        }
        Ok(())
    }
}

impl Shape {
    fn validate(&self, at: &At) -> Result<()> {
        let point = |name: &str, p: [f64; 2]| check_each(&at.field(name), p, -MAX_COORDINATE, MAX_COORDINATE);
        let unit = |name: &str, v: f64| check_range(&at.field(name), v, 0.0, 1.0);
        let colour = |name: &str, c: [f64; 3]| check_colour(&at.field(name), c);
        let edge = |c: &Option<[f64; 3]>| c.map_or(Ok(()), |c| colour("edge_color", c));
        match self {
            Shape::Point { position, size, color, opacity, .. } => {
                point("position", *position)?;
                check_range(&at.field("size"), *size, 0.0, MAX_COORDINATE)?;
                colour("color", *color)?;
                unit("opacity", *opacity)
            }
            Shape::Triangle { points, colors, opacity } => {
                let (points_at, colors_at) = (at.field("points"), at.field("colors"));
                for (i, p) in points.iter().enumerate() {
                    check_each(&points_at.index(i), *p, -MAX_COORDINATE, MAX_COORDINATE)?;
                }
                for (i, c) in colors.iter().enumerate() {
                    check_colour(&colors_at.index(i), *c)?;
                }
                unit("opacity", *opacity)
            }
            Shape::Circle { center, radius, color, edge_color, softness, opacity } => {
                point("center", *center)?;
                check_range(&at.field("radius"), *radius, 0.0, MAX_COORDINATE)?;
                colour("color", *color)?;
                edge(edge_color)?;
                unit("softness", *softness)?;
                unit("opacity", *opacity)
            }
            Shape::SphereCircle { longitude, latitude, angular_radius, color, edge_color, softness, opacity } => {
                check_range(&at.field("longitude"), *longitude, -MAX_COORDINATE, MAX_COORDINATE)?;
                check_range(&at.field("latitude"), *latitude, -90.0, 90.0)?;
                check_range(&at.field("angular_radius"), *angular_radius, 0.0, 180.0)?;
                colour("color", *color)?;
                edge(edge_color)?;
                unit("softness", *softness)?;
                unit("opacity", *opacity)
            }
        }
    }
}
