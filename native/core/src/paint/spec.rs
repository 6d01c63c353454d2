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
#[serde(tag = "type", rename_all = "snake_case", try_from = "ShapeFields")]
pub enum Shape {
    /// A dot `size` pixels across: a disc (`round`) or an axis-aligned square.
    Point { position: [f64; 2], size: f64, color: [f64; 3], round: bool, opacity: f64 },
    /// A triangle whose vertex colours are interpolated across it (Gouraud).
    Triangle { points: [[f64; 2]; 3], colors: [[f64; 3]; 3], opacity: f64 },
    /// A disc whose colour goes from `color` at the centre to `edge_color` at the radius.
    Circle {
        center: [f64; 2],
        radius: f64,
        color: [f64; 3],
        /// Defaults to `color`.
        #[serde(skip_serializing_if = "Option::is_none")]
        edge_color: Option<[f64; 3]>,
        softness: f64,
        opacity: f64,
    },
    /// A true spherical cap: round on the sphere, wherever it is, poles included.
    SphereCircle {
        longitude: f64,
        latitude: f64,
        angular_radius: f64,
        color: [f64; 3],
        #[serde(skip_serializing_if = "Option::is_none")]
        edge_color: Option<[f64; 3]>,
        softness: f64,
        opacity: f64,
    },
}

#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "snake_case")]
enum ShapeType {
    Point,
    Triangle,
    Circle,
    SphereCircle,
}

/// A shape as read: every kind's fields, each optional. serde reads a shape into this field
/// by field as they come; its derive for a `type`-tagged enum would first copy the whole
/// object into a buffer of its own, which was a seventh of parsing a painting.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ShapeFields {
    #[serde(rename = "type")]
    kind: ShapeType,
    position: Option<[f64; 2]>,
    size: Option<f64>,
    color: Option<[f64; 3]>,
    round: Option<bool>,
    opacity: Option<f64>,
    points: Option<[[f64; 2]; 3]>,
    colors: Option<[[f64; 3]; 3]>,
    center: Option<[f64; 2]>,
    radius: Option<f64>,
    edge_color: Option<[f64; 3]>,
    softness: Option<f64>,
    longitude: Option<f64>,
    latitude: Option<f64>,
    angular_radius: Option<f64>,
}

impl TryFrom<ShapeFields> for Shape {
    type Error = String;

    /// The shape `f.kind` names, its fields' defaults filled in; a field of another kind or a
    /// missing required one is an error (the schema refuses both first, in the user's words).
    fn try_from(f: ShapeFields) -> std::result::Result<Shape, String> {
        let given = [
            ("position", f.position.is_some()),
            ("size", f.size.is_some()),
            ("round", f.round.is_some()),
            ("points", f.points.is_some()),
            ("colors", f.colors.is_some()),
            ("center", f.center.is_some()),
            ("radius", f.radius.is_some()),
            ("edge_color", f.edge_color.is_some()),
            ("softness", f.softness.is_some()),
            ("longitude", f.longitude.is_some()),
            ("latitude", f.latitude.is_some()),
            ("angular_radius", f.angular_radius.is_some()),
            ("color", f.color.is_some()),
        ];
        let own: &[&str] = match f.kind {
            ShapeType::Point => &["position", "size", "color", "round"],
            ShapeType::Triangle => &["points", "colors"],
            ShapeType::Circle => &["center", "radius", "color", "edge_color", "softness"],
            ShapeType::SphereCircle => &["longitude", "latitude", "angular_radius", "color", "edge_color", "softness"],
        };
        if let Some((name, _)) = given.iter().find(|(name, set)| *set && !own.contains(name)) {
            return Err(format!("unknown field `{name}` for a {:?}", f.kind));
        }
        let missing = |name: &str| format!("missing field `{name}` for a {:?}", f.kind);
        // The defaults the kinds share.
        let (color, opacity, softness) =
            (f.color.unwrap_or([1.0; 3]), f.opacity.unwrap_or(1.0), f.softness.unwrap_or(0.0));
        Ok(match f.kind {
            ShapeType::Point => Shape::Point {
                position: f.position.ok_or_else(|| missing("position"))?,
                size: f.size.unwrap_or(8.0),
                color,
                round: f.round.unwrap_or(true),
                opacity,
            },
            ShapeType::Triangle => Shape::Triangle {
                points: f.points.ok_or_else(|| missing("points"))?,
                colors: f.colors.unwrap_or([[1.0; 3]; 3]),
                opacity,
            },
            ShapeType::Circle => Shape::Circle {
                center: f.center.ok_or_else(|| missing("center"))?,
                radius: f.radius.unwrap_or(40.0),
                color,
                edge_color: f.edge_color,
                softness,
                opacity,
            },
            ShapeType::SphereCircle => Shape::SphereCircle {
                longitude: f.longitude.unwrap_or(0.0),
                latitude: f.latitude.unwrap_or(0.0),
                angular_radius: f.angular_radius.unwrap_or(10.0),
                color,
                edge_color: f.edge_color,
                softness,
                opacity,
            },
        })
    }
}

impl PaintSpec {
    /// Parse and validate a painting given as a JSON value (field paths start at the painting).
    pub fn from_value(value: serde_json::Value) -> Result<PaintSpec> {
        schema::parse::<PaintSpec>(value, &PAINTING, "painting")?.checked()
    }

    /// The painting, its every value checked as `from_value` checks a parsed one (for one
    /// deserialised from other typed input).
    pub fn checked(self) -> Result<PaintSpec> {
        self.validate(&At::root(""))?;
        Ok(self)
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

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn a_shape_gets_its_kinds_defaults_and_only_its_kinds_fields() {
        let read = |v: serde_json::Value| serde_json::from_value::<Shape>(v);
        let point = Shape::Point { position: [1.0, 2.0], size: 8.0, color: [1.0; 3], round: true, opacity: 1.0 };
        assert_eq!(read(json!({"position": [1, 2], "type": "point"})).unwrap(), point);
        let cap = read(json!({"type": "sphere_circle"})).unwrap();
        assert_eq!(
            cap,
            Shape::SphereCircle {
                longitude: 0.0,
                latitude: 0.0,
                angular_radius: 10.0,
                color: [1.0; 3],
                edge_color: None,
                softness: 0.0,
                opacity: 1.0
            }
        );
        let circle =
            read(json!({"type": "circle", "center": [3, 4], "edge_color": [0, 0, 1], "opacity": 0.5})).unwrap();
        assert_eq!(
            circle,
            Shape::Circle {
                center: [3.0, 4.0],
                radius: 40.0,
                color: [1.0; 3],
                edge_color: Some([0.0, 0.0, 1.0]),
                softness: 0.0,
                opacity: 0.5
            }
        );
        for shape in [point, cap, circle] {
            assert_eq!(read(serde_json::to_value(&shape).unwrap()).unwrap(), shape, "{shape:?} read back");
        }
        let e = read(json!({"type": "point", "position": [0, 0], "radius": 3})).unwrap_err().to_string();
        assert!(e.contains("unknown field `radius`"), "{e}");
        assert!(read(json!({"type": "triangle"})).unwrap_err().to_string().contains("missing field `points`"));
        assert!(read(json!({"type": "square"})).is_err());
        assert!(read(json!({"type": "circle", "center": [0, 0], "zz": 1})).is_err());
    }
}
