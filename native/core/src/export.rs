//! A bake streamed into a file: a validated recipe's rows are baked a band at a time as the
//! file's writer (`files`) asks for them, so only a band of its passes is ever in memory.

use std::borrow::Cow;
use std::ops::Range;
use std::path::Path;

use crate::bake::{bake_rows, chosen_texture, Band};
use crate::error::Result;
use crate::files::{matcap_band_rows, write_matcap, Format, MatcapRows};
use crate::job::Job;
use crate::recipe::{Recipe, ValidRecipe};
use crate::texture::Texture;

/// A validated recipe's rows, each band baked when the file needs it (`bake_rows`), as
/// `job`'s work.
struct BakedRows<'a> {
    recipe: &'a Recipe,
    texture: Option<&'a Texture>,
    job: &'a Job,
}

impl MatcapRows for BakedRows<'_> {
    fn size(&self) -> usize {
        self.recipe.size as usize
    }

    fn passes(&self, rows: Range<usize>) -> Result<[Cow<'_, [f32]>; 2]> {
        let Band { diffuse, specular, .. } = bake_rows(self.recipe, self.texture, rows, self.job)?;
        Ok([Cow::Owned(diffuse), Cow::Owned(specular)])
    }
}

/// Bake a valid recipe straight into `path` as `format`, a band of rows at a time,
/// atomically (as `files::save`): only a band of its passes is ever in memory. `texture`, when
/// given, replaces the recipe's own (`chosen_texture`). An existing file is refused before anything is baked. As
/// `job`'s work, a unit a row: cancelled, it stops within a band and leaves no file (and an
/// earlier one of that name as it was).
pub fn bake_to_file(
    recipe: &ValidRecipe,
    texture: Option<&Texture>,
    path: &Path,
    format: Format,
    overwrite: bool,
    job: &Job,
) -> Result<()> {
    let mut own = None;
    let texture = chosen_texture(recipe, texture, &mut own, job)?;
    job.expect(recipe.size as u64);
    let rows = BakedRows { recipe, texture, job };
    write_matcap(&rows, path, format, overwrite, matcap_band_rows(recipe.size as usize))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;
    use crate::files::save;
    use crate::files::tests::{textured, FORMATS};
    use crate::recipe::Samples;
    use crate::{bake, bake_with_texture};

    #[test]
    fn a_recipe_baked_band_by_band_writes_the_whole_bake_s_file() {
        // Sizes that are and are not whole bands (and EXR blocks of 16 rows), one row, and bands
        // of one row, of less than a block, and of more rows than the image.
        let dir = tempfile::tempdir().unwrap();
        for size in [1, 15, 16, 40] {
            let (recipe, texture) = textured(size);
            let m = bake_with_texture(&recipe, Some(&texture));
            for format in FORMATS {
                let whole = dir.path().join("whole");
                save(m.passes(), &whole, format, true).unwrap();
                for band_rows in [1, 7, 16, 17, 64] {
                    let streamed = dir.path().join("streamed");
                    let baked = BakedRows { recipe: &recipe, texture: Some(&texture), job: &Job::default() };
                    write_matcap(&baked, &streamed, format, true, band_rows).unwrap();
                    let case = format!("{size}², bands of {band_rows} rows");
                    assert!(std::fs::read(&whole).unwrap() == std::fs::read(&streamed).unwrap(), "{case}: {format:?}");
                    write_matcap(&m.passes(), &streamed, format, true, band_rows).unwrap();
                    assert!(std::fs::read(&whole).unwrap() == std::fs::read(&streamed).unwrap(), "{case}: {format:?}");
                }
            }
        }
    }

    #[test]
    fn a_cancelled_export_leaves_no_file_and_the_earlier_one_intact() {
        let dir = tempfile::tempdir().unwrap();
        // Two bands of rows at least in every format; the job is cancelled once the first is
        // baked, so the file stops in the middle.
        let recipe = ValidRecipe::new(Recipe { size: 2048, samples: Samples::Fixed(4), ..Recipe::default() }).unwrap();
        for format in FORMATS {
            let path = dir.path().join(format!("kept-{format:?}"));
            std::fs::write(&path, b"precious").unwrap();
            let job = Job::default();
            let outcome = std::thread::scope(|s| {
                let export = s.spawn(|| bake_to_file(&recipe, None, &path, format, true, &job));
                while job.progress() == 0.0 {
                    std::thread::yield_now();
                }
                job.cancel();
                export.join().unwrap()
            });
            assert!(matches!(outcome, Err(Error::Cancelled)), "{format:?}: {outcome:?}");
            assert!(job.progress() < 1.0, "{format:?}");
            assert_eq!(std::fs::read(&path).unwrap(), b"precious", "{format:?}");
        }
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), FORMATS.len(), "no temporary file is left: {names:?}");
    }

    #[test]
    fn bake_to_file_writes_what_save_does_and_refuses_before_baking() {
        let dir = tempfile::tempdir().unwrap();
        let recipe = ValidRecipe::new(Recipe { size: 24, ..Recipe::default() }).unwrap();
        for format in FORMATS {
            let (saved, baked) = (dir.path().join("saved"), dir.path().join("baked"));
            save(bake(&recipe).unwrap().passes(), &saved, format, true).unwrap();
            bake_to_file(&recipe, None, &baked, format, true, &Job::default()).unwrap();
            assert!(std::fs::read(&saved).unwrap() == std::fs::read(&baked).unwrap(), "{format:?}");
        }
        let kept = dir.path().join("kept.png");
        std::fs::write(&kept, b"precious").unwrap();
        // Refused before the bake: a recipe whose texture file is missing fails on the texture
        // first, so here the texture is valid and the file is what stops it.
        let err = bake_to_file(&recipe, None, &kept, Format::Png8, false, &Job::default()).unwrap_err();
        assert!(matches!(err, Error::Exists { .. }), "{err}");
        assert_eq!(std::fs::read(&kept).unwrap(), b"precious");
        // Refused before the bake: a recipe that is not valid never reaches it.
        let err = ValidRecipe::new(Recipe { size: 0, ..Recipe::default() }).unwrap_err();
        assert!(err.to_string().starts_with("size: "), "{err}");
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert!(!names.iter().any(|n| n.to_string_lossy().ends_with(".part")), "{names:?}");
    }
}
