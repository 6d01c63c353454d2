//! Every WGSL kernel in shaders/ parses and validates with naga (wgpu's shader compiler), with
//! no GPU involved: a broken shader fails here, on any machine, before a device sees it.

use std::path::Path;

#[test]
fn every_shader_validates() {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shaders");
    let mut shaders: Vec<_> = std::fs::read_dir(&folder)
        .expect("the shaders folder")
        .map(|entry| entry.expect("a folder entry").path())
        .filter(|path| path.extension().is_some_and(|e| e == "wgsl"))
        .collect();
    shaders.sort();
    assert!(!shaders.is_empty(), "no shaders in {}", folder.display());
    for path in shaders {
        let source = std::fs::read_to_string(&path).expect("a readable shader");
        let module = naga::front::wgsl::parse_str(&source)
            .unwrap_or_else(|e| panic!("{}", e.emit_to_string_with_path(&source, &path.display().to_string())));
        // The capabilities every adapter has (none beyond the baseline).
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty())
            .validate(&module)
            .unwrap_or_else(|e| panic!("{}", e.emit_to_string_with_path(&source, &path.display().to_string())));
    }
}

#[test]
fn a_broken_shader_is_caught() {
    // The check above can fail: a type error naga must refuse.
    let module = naga::front::wgsl::parse_str("fn f() -> f32 { return 1u; }").expect("it parses");
    let validated =
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty())
            .validate(&module);
    assert!(validated.is_err());
}
