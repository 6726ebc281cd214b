//! Helpers shared by the crate's integration tests: OpenFOAM and private folders (the paper's
//! grain model is `dem::presets`).

#![allow(dead_code)]

use coupling::openfoam::Installation;

/// The installed OpenFOAM, or None with the reason printed (an error when CI requires it).
pub fn openfoam() -> Option<Installation> {
    match Installation::locate() {
        Ok(i) => Some(i),
        Err(e) if std::env::var_os("SHEETFLOW_REQUIRE_OPENFOAM").is_some() => {
            panic!("SHEETFLOW_REQUIRE_OPENFOAM is set but OpenFOAM is not usable: {e}")
        }
        Err(e) => {
            eprintln!("skipped: {e}");
            None
        }
    }
}

/// A private folder (0700, as a home or a `mktemp -d` folder is; tempfile's are 0755): the
/// socket transport must work from it, as root too (`coupling::foam_fluid::Launch`).
pub fn private_tempdir() -> tempfile::TempDir {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    std::fs::set_permissions(dir.path(), std::fs::Permissions::from_mode(0o700)).unwrap();
    dir
}
