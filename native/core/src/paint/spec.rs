//! A painting as data (docs/painting.md): a canvas size, a background (colour or image) and an
//! ordered list of shapes. Shapes are retained, so the background can change at any time.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::recipe::{check_colour, check_int, check_range, MAX_COORDINATE};

pub const MAX_CANVAS_SIDE: u32 = 8192;
pub const MAX_SHAPES: usize = 100_000;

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

fn join(prefix: &str, field: &str) -> String {
    if prefix.is_empty() {
        field.to_string()
    } else {
        format!("{prefix}.{field}")
    }
}

fn check_point(field: &str, p: [f64; 2]) -> Result<()> {
    for (i, v) in p.iter().enumerate() {
        check_range(&format!("{field}[{i}]"), *v, -MAX_COORDINATE, MAX_COORDINATE)?;
    }
    Ok(())
}

impl PaintSpec {
    /// Parse and validate a painting given as a JSON value (field paths start at the painting).
    pub fn from_value(value: serde_json::Value) -> Result<PaintSpec> {
        let spec: PaintSpec = serde_path_to_error::deserialize(value).map_err(crate::recipe::parse_error)?;
        spec.validate("")?;
        Ok(spec)
    }

    /// Check every value; `prefix` is the painting's own path (`texture.paint` in a recipe).
    pub fn validate(&self, prefix: &str) -> Result<()> {
        check_int(&join(prefix, "width"), self.width, 1, MAX_CANVAS_SIDE)?;
        check_int(&join(prefix, "height"), self.height, 1, MAX_CANVAS_SIDE)?;
        check_colour(&join(prefix, "background"), self.background)?;
        if let Some(path) = &self.image {
            if path.as_os_str().is_empty() {
                return Err(Error::invalid(join(prefix, "image"), "must be a file path, not empty"));
            }
        }
        if self.shapes.len() > MAX_SHAPES {
            return Err(Error::invalid(
                join(prefix, "shapes"),
                format!("at most {MAX_SHAPES} shapes (got {})", self.shapes.len()),
            ));
        }
        for (i, shape) in self.shapes.iter().enumerate() {
            shape.validate(&join(prefix, &format!("shapes[{i}]")))?;
        }
        Ok(())
    }
}

impl Shape {
    fn validate(&self, at: &str) -> Result<()> {
        let f = |name: &str| format!("{at}.{name}");
        match self {
            Shape::Point { position, size, color, opacity, .. } => {
                check_point(&f("position"), *position)?;
                check_range(&f("size"), *size, 0.0, MAX_COORDINATE)?;
                check_colour(&f("color"), *color)?;
                check_range(&f("opacity"), *opacity, 0.0, 1.0)
            }
            Shape::Triangle { points, colors, opacity } => {
                for (i, p) in points.iter().enumerate() {
                    check_point(&f(&format!("points[{i}]")), *p)?;
                }
                for (i, c) in colors.iter().enumerate() {
                    check_colour(&f(&format!("colors[{i}]")), *c)?;
                }
                check_range(&f("opacity"), *opacity, 0.0, 1.0)
            }
            Shape::Circle { center, radius, color, edge_color, softness, opacity } => {
                check_point(&f("center"), *center)?;
                check_range(&f("radius"), *radius, 0.0, MAX_COORDINATE)?;
                check_colour(&f("color"), *color)?;
                if let Some(e) = edge_color {
                    check_colour(&f("edge_color"), *e)?;
                }
                check_range(&f("softness"), *softness, 0.0, 1.0)?;
                check_range(&f("opacity"), *opacity, 0.0, 1.0)
            }
            Shape::SphereCircle { longitude, latitude, angular_radius, color, edge_color, softness, opacity } => {
                check_range(&f("longitude"), *longitude, -MAX_COORDINATE, MAX_COORDINATE)?;
                check_range(&f("latitude"), *latitude, -90.0, 90.0)?;
                check_range(&f("angular_radius"), *angular_radius, 0.0, 180.0)?;
                check_colour(&f("color"), *color)?;
                if let Some(e) = edge_color {
                    check_colour(&f("edge_color"), *e)?;
                }
                check_range(&f("softness"), *softness, 0.0, 1.0)?;
                check_range(&f("opacity"), *opacity, 0.0, 1.0)
            }
        }
    }
}
