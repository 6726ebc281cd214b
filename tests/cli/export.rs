//! `sheetflow export vtk`: the series reads back in Python's VTK with the particles' fields
//! (exact counts and values as written).

use crate::common::*;
use std::process::Command;

/// `export vtk` writes a ParaView series that an independent reader, VTK's own Python
/// bindings (Debian's python3-vtk9 through /usr/bin/python3), reads back: every file of the
/// .pvd opens, the particle files have one point per grain, and a field's values (velocity
/// x of every grain of the last snapshot) equal the snapshot's to 1e-12 relative (vtkio
/// writes f64 arrays). Skipped with the reason where VTK's Python is missing; test.sh
/// installs it and requires the test (SHEETFLOW_REQUIRE_VTK).
#[test]
fn exported_vtk_series_reads_back_in_python_vtk() {
    let has_vtk = Command::new("/usr/bin/python3")
        .args(["-c", "import vtk"])
        .status()
        .is_ok_and(|s| s.success());
    if !has_vtk {
        assert!(
            std::env::var_os("SHEETFLOW_REQUIRE_VTK").is_none(),
            "SHEETFLOW_REQUIRE_VTK is set but /usr/bin/python3 cannot import vtk"
        );
        eprintln!("skipped: /usr/bin/python3 cannot import vtk (scripts/install-python-vtk.sh installs python3-vtk9)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(
        dir.path(),
        "quick.toml",
        &quick_case(&[("coupling.periods", 0.02.into())]),
    );
    let out = dir.path().join("run");
    run_into(dir.path(), &case, &out);
    let printed = succeeded(&sheetflow(dir.path(), &["export", "vtk", out.to_str().unwrap()]));
    assert!(printed.contains("3 snapshots exported"), "{printed}");
    let last = sheetflow::run::snapshots::read(&out.join("snapshots/00000040.bin")).unwrap();
    let expected: Vec<String> = last.field("velocity").unwrap()[0]
        .iter()
        .map(|v| format!("{v:e}"))
        .collect();
    std::fs::write(dir.path().join("expected.txt"), expected.join("\n")).unwrap();
    let script = r#"
import sys, os, xml.etree.ElementTree as ET
import vtk
folder = sys.argv[1]
expected = [float(v) for v in open(sys.argv[2]).read().split()]
files = [d.get("file") for d in ET.parse(os.path.join(folder, "series.pvd")).getroot().iter("DataSet")]
assert len(files) == 9, files
for name in files:
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(os.path.join(folder, name))
    r.Update()
    g = r.GetOutput()
    if name.startswith("particles"):
        assert g.GetNumberOfPoints() == 495, (name, g.GetNumberOfPoints())
        for field in ["diameter", "class", "velocity", "angular_velocity", "force_magnitude"]:
            assert g.GetPointData().GetArray(field) is not None, (name, field)
    elif name.startswith("fluid"):
        assert g.GetNumberOfPoints() > 0 and g.GetPointData().GetArray("u") is not None, name
    else:
        assert g.GetNumberOfCells() == 3, name
r = vtk.vtkXMLUnstructuredGridReader()
r.SetFileName(os.path.join(folder, "particles_00000040.vtu"))
r.Update()
v = r.GetOutput().GetPointData().GetArray("velocity")
for i, e in enumerate(expected):
    got = v.GetComponent(i, 0)
    assert abs(got - e) <= 1e-12 * max(abs(e), 1e-300), (i, got, e)
print("read", len(files), "files")
"#;
    let o = Command::new("/usr/bin/python3")
        .args([
            "-c",
            script,
            out.join("vtk").to_str().unwrap(),
            dir.path().join("expected.txt").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "VTK could not read the series back:\n{}\n{}",
        stdout(&o),
        stderr(&o)
    );
    assert!(stdout(&o).contains("read 9 files"), "{}", stdout(&o));
}
