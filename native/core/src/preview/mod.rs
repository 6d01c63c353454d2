//! Matcaps on meshes without Blender's GL (docs/preview.md#what-it-draws): meshes from files or from Blender,
//! a camera, a matcap from a bake or a file, a CPU renderer that draws them as Workbench
//! does, and contact sheets of one mesh with many matcaps.

pub mod camera;
pub mod load;
pub mod matcap;
pub mod mesh;
pub mod render;
pub mod sheet;

pub use camera::{Camera, Workbench};
pub use load::load_mesh;
pub use matcap::MatcapImage;
pub use mesh::Mesh;
pub use render::{render, render_cancellable, Image, Object, Settings};
pub use sheet::{contact_sheet, contact_sheet_cancellable, Cell, Layout};
