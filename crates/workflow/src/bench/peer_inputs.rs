//! Inputs for the peer DEM codes LAMMPS and LIGGGHTS, and parsing of the timing lines in their logs.
//!
//! The benchmark runs the reference scene in sheetflow and in both peer codes with the same physics:
//! polydisperse spheres of one density in a box that is periodic along x, a flat bed wall at y = 0,
//! flat side walls at z = 0 and z = width, gravity along −y, and a linear spring-dashpot contact
//! with tangential history and Coulomb friction whose damping force is m_eff·γ·v in both codes.
//! Every particle pair and every particle-wall contact uses the same k_n, k_t, γ_n, γ_t and μ, so a
//! single atom type with a per-atom diameter gives the scene exactly. Both inputs hold two `run`
//! commands, the settled bed and then the shaken bed, so each log holds two "Loop time of" lines.
//!
//! In the shaken run the group of particles above `shake_y_min` (chosen when that run starts) feels a
//! horizontal body force along +x of mass · A · sin(2π t / T), with t measured from the start of the
//! shaken run. Both codes express it as a second `fix gravity` on that group whose magnitude is an
//! equal-style variable of the step number, which both codes evaluate every step.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::io;
use std::path::Path;

/// Everything the peer codes need to run the reference scene; built by the program from the case file and the settled bed.
#[derive(Debug, Clone, PartialEq)]
pub struct PeerScene {
    /// Particle centres in metres, with x in [0, length), y in (0, height) and z in (0, width).
    pub positions: Vec<[f64; 3]>,
    /// Particle diameters in metres, one per position.
    pub diameters: Vec<f64>,
    /// Particle density in kg/m³, the same for all particles.
    pub density: f64,
    /// Length of the periodic box along x in metres.
    pub length: f64,
    /// Distance between the side walls at z = 0 and z = width, in metres.
    pub width: f64,
    /// Top of the simulation box along y in metres, above every particle.
    pub height: f64,
    /// Magnitude of the (buoyancy-reduced) gravitational acceleration in m/s², acting along −y.
    pub gravity: f64,
    /// Normal spring stiffness in N/m.
    pub kn: f64,
    /// Tangential spring stiffness in N/m.
    pub kt: f64,
    /// Normal damping rate in 1/s; the damping force is m_eff·γ_n·v_n.
    pub gamma_n: f64,
    /// Tangential damping rate in 1/s; the damping force is m_eff·γ_t·v_t.
    pub gamma_t: f64,
    /// Coulomb friction coefficient, for particle pairs and particle-wall contacts alike.
    pub friction: f64,
    /// Time step in seconds.
    pub dt: f64,
    /// Neighbour-list skin in metres; lists are rebuilt when some particle has moved more than half of it.
    pub skin: f64,
    /// Number of steps of the settled run.
    pub settled_steps: u64,
    /// Number of steps of the shaken run that follows the settled run.
    pub shaken_steps: u64,
    /// Amplitude of the horizontal shaking acceleration in m/s² (0.3·9.81 for the reference scene).
    pub shake_amplitude: f64,
    /// Period of the shaking in seconds.
    pub shake_period: f64,
    /// Height in metres above which particles belong to the shaken group.
    pub shake_y_min: f64,
}

/// The wall-clock time one `run` command took, as a LAMMPS or LIGGGHTS log reports it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopTime {
    /// Wall-clock time of the run loop in seconds.
    pub seconds: f64,
    /// Number of MPI processes the run used.
    pub procs: u32,
    /// Number of time steps of the run.
    pub steps: u64,
    /// Number of atoms (particles) at the end of the run.
    pub atoms: u64,
}

impl LoopTime {
    /// Returns the wall-clock time per particle and per step in nanoseconds, or NaN when the run had no steps or no atoms.
    pub fn ns_per_particle_step(&self) -> f64 {
        let particle_steps = self.steps as f64 * self.atoms as f64;
        if particle_steps > 0.0 {
            self.seconds / particle_steps * 1e9
        } else {
            f64::NAN
        }
    }
}

/// Returns every "Loop time of X on N procs for S steps with A atoms" line of a LAMMPS or LIGGGHTS log, in order.
///
/// LIGGGHTS appends ", finish time ..." to the line, which is ignored. Lines that start like a
/// loop-time line but do not parse are skipped.
pub fn parse_loop_times(log: &str) -> Vec<LoopTime> {
    log.lines().filter_map(parse_loop_time_line).collect()
}

/// Parses one "Loop time of X on N procs for S steps with A atoms" line, wherever it sits in the line.
fn parse_loop_time_line(line: &str) -> Option<LoopTime> {
    let (_, rest) = line.split_once("Loop time of ")?;
    let words: Vec<&str> = rest.split_whitespace().map(|w| w.trim_end_matches(',')).collect();
    match words.as_slice() {
        [seconds, "on", procs, "procs" | "proc", "for", steps, "steps" | "step", "with", atoms, "atoms" | "atom", ..] =>
        {
            let seconds: f64 = seconds.parse().ok()?;
            if !seconds.is_finite() || seconds < 0.0 {
                return None;
            }
            Some(LoopTime {
                seconds,
                procs: procs.parse().ok()?,
                steps: steps.parse().ok()?,
                atoms: atoms.parse().ok()?,
            })
        }
        _ => None,
    }
}

/// Writes the LAMMPS input `dir/lammps.in` and its data file `dir/lammps.data` for the scene.
///
/// The input reads its data file by the relative name `lammps.data`, so LAMMPS must run with `dir` as
/// its working directory. It uses `atom_style sphere`, `pair_style gran/hooke/history` and
/// `fix wall/gran hooke/history` for the bed and side walls, with `newton off` as in the LIGGGHTS input.
pub fn write_lammps(scene: &PeerScene, dir: &Path) -> io::Result<()> {
    scene.validate()?;
    std::fs::write(dir.join("lammps.data"), data_file(scene, "sphere"))?;
    std::fs::write(dir.join("lammps.in"), lammps_input(scene))
}

/// Writes the LIGGGHTS input `dir/liggghts.in` and its data file `dir/liggghts.data` for the scene.
///
/// The input reads its data file by the relative name `liggghts.data`, so LIGGGHTS must run with `dir`
/// as its working directory. It uses `atom_style granular`, `pair_style gran model hooke/stiffness
/// tangential history` with material properties from `fix property/global`, and one primitive
/// `fix wall/gran` for each of the three walls; `newton off` is required for the shear history.
pub fn write_liggghts(scene: &PeerScene, dir: &Path) -> io::Result<()> {
    scene.validate()?;
    std::fs::write(dir.join("liggghts.data"), data_file(scene, "granular"))?;
    std::fs::write(dir.join("liggghts.in"), liggghts_input(scene))
}

impl PeerScene {
    /// Checks that the scene can be written: matching lengths, positive sizes and every particle inside the box.
    fn validate(&self) -> io::Result<()> {
        let invalid = |message: String| Err(io::Error::new(io::ErrorKind::InvalidInput, message));
        if self.positions.is_empty() {
            return invalid("the peer scene has no particles".into());
        }
        if self.positions.len() != self.diameters.len() {
            return invalid(format!(
                "the peer scene has {} positions but {} diameters",
                self.positions.len(),
                self.diameters.len()
            ));
        }
        self.validate_numbers()?;
        self.validate_particles()
    }

    /// Checks the scene's numbers: the sizes, density, stiffness, step and shaking period
    /// positive, the rest not negative, all finite.
    fn validate_numbers(&self) -> io::Result<()> {
        let invalid = |message: String| Err(io::Error::new(io::ErrorKind::InvalidInput, message));
        let positive = [
            ("density", self.density),
            ("length", self.length),
            ("width", self.width),
            ("height", self.height),
            ("kn", self.kn),
            ("dt", self.dt),
            ("shake_period", self.shake_period),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return invalid(format!(
                    "the peer scene's {name} must be positive and finite, not {value}"
                ));
            }
        }
        let non_negative = [
            ("gravity", self.gravity),
            ("kt", self.kt),
            ("gamma_n", self.gamma_n),
            ("gamma_t", self.gamma_t),
            ("friction", self.friction),
            ("skin", self.skin),
            ("shake_amplitude", self.shake_amplitude),
        ];
        for (name, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return invalid(format!(
                    "the peer scene's {name} must be non-negative and finite, not {value}"
                ));
            }
        }
        if !self.shake_y_min.is_finite() {
            return invalid(format!(
                "the peer scene's shake_y_min must be finite, not {}",
                self.shake_y_min
            ));
        }
        Ok(())
    }

    /// Checks each particle: a positive diameter, a finite position inside the box and
    /// between the side walls.
    fn validate_particles(&self) -> io::Result<()> {
        let invalid = |message: String| Err(io::Error::new(io::ErrorKind::InvalidInput, message));
        for (i, (p, &d)) in self.positions.iter().zip(&self.diameters).enumerate() {
            if !(d.is_finite() && d > 0.0) {
                return invalid(format!("particle {i} has diameter {d}, which is not positive"));
            }
            if !p.iter().all(|c| c.is_finite()) {
                return invalid(format!("particle {i} has a non-finite position {p:?}"));
            }
            if !(p[1] > 0.0 && p[1] < self.height) {
                return invalid(format!(
                    "particle {i} has y = {} m, outside the box (0, {}) m",
                    p[1], self.height
                ));
            }
            if !(p[2] > 0.0 && p[2] < self.width) {
                return invalid(format!(
                    "particle {i} has z = {} m, outside the side walls (0, {}) m",
                    p[2], self.width
                ));
            }
        }
        Ok(())
    }

    /// Returns the thermo interval in steps for a run of `steps` steps: a fifth of the run, at most 5000 steps.
    ///
    /// For the reference scene this is 4000 steps, 0.8 of the shaking period, so that the five thermo
    /// lines of the shaken run sample five different phases of the shaking rather than always the same one.
    fn thermo_interval(steps: u64) -> u64 {
        (steps / 5).clamp(1, 5000)
    }

    /// Returns the equal-style variable formula of the shaking acceleration in m/s², a function of the step number.
    fn shake_formula(&self) -> String {
        let phase_per_step = 2.0 * PI * self.dt / self.shake_period;
        format!(
            "{}*sin({}*(step-{}))",
            num(self.shake_amplitude),
            num(phase_per_step),
            self.settled_steps
        )
    }
}

/// Formats a number for a LAMMPS or LIGGGHTS input so that it reads back exactly, in plain or exponent notation.
fn num(x: f64) -> String {
    let magnitude = x.abs();
    if x == 0.0 || (1e-3..1e9).contains(&magnitude) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Returns the data file, whose atom lines read `id type diameter density x y z` for both atom styles.
fn data_file(scene: &PeerScene, atom_style: &str) -> String {
    let mut out = String::with_capacity(64 * scene.positions.len() + 512);
    let _ = writeln!(
        out,
        "sheetflow reference scene, {} spheres, written by sheetflow",
        scene.positions.len()
    );
    let _ = writeln!(out);
    let _ = writeln!(out, "{} atoms", scene.positions.len());
    let _ = writeln!(out, "1 atom types");
    let _ = writeln!(out);
    let _ = writeln!(out, "0 {} xlo xhi", num(scene.length));
    let _ = writeln!(out, "0 {} ylo yhi", num(scene.height));
    let _ = writeln!(out, "0 {} zlo zhi", num(scene.width));
    let _ = writeln!(out);
    let _ = writeln!(out, "Atoms # {atom_style}");
    let _ = writeln!(out);
    for (i, (p, &d)) in scene.positions.iter().zip(&scene.diameters).enumerate() {
        let mut x = p[0].rem_euclid(scene.length);
        if x >= scene.length {
            x = 0.0;
        }
        let _ = writeln!(
            out,
            "{} 1 {} {} {} {} {}",
            i + 1,
            num(d),
            num(scene.density),
            num(x),
            num(p[1]),
            num(p[2])
        );
    }
    out
}

/// Returns the header comment shared by both inputs, describing the scene in words.
fn header(scene: &PeerScene, code: &str) -> String {
    format!(
        "# {code} input for the sheetflow reference scene, written by sheetflow.\n\
         # {n} spheres of density {rho} kg/m3 in a box periodic along x (length {l} m), with a bed wall at y = 0\n\
         # and side walls at z = 0 and z = {w} m; gravity {g} m/s2 along -y.\n\
         # Linear spring-dashpot contact with tangential history: kn = {kn} N/m, kt = {kt} N/m,\n\
         # damping force m_eff*gamma*v with gamma_n = {gn} 1/s and gamma_t = {gt} 1/s, friction {mu}.\n\
         # Run 1: {s1} settled steps. Run 2: {s2} steps in which the particles above y = {ymin} m feel\n\
         # mass * {amp} m/s2 * sin(2 pi t / {period} s) along +x, with t counted from the start of run 2.\n",
        n = scene.positions.len(),
        rho = num(scene.density),
        l = num(scene.length),
        w = num(scene.width),
        g = num(scene.gravity),
        kn = num(scene.kn),
        kt = num(scene.kt),
        gn = num(scene.gamma_n),
        gt = num(scene.gamma_t),
        mu = num(scene.friction),
        s1 = scene.settled_steps,
        s2 = scene.shaken_steps,
        ymin = num(scene.shake_y_min),
        amp = num(scene.shake_amplitude),
        period = num(scene.shake_period),
    )
}

/// Returns the commands both codes share for the two runs: thermo output, the settled run, the shaken group and force, and the shaken run.
fn runs(scene: &PeerScene) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "thermo_style    custom step atoms ke cpu");
    let _ = writeln!(out, "thermo_modify   lost error norm no");
    let _ = writeln!(
        out,
        "thermo          {}",
        PeerScene::thermo_interval(scene.settled_steps)
    );
    let _ = writeln!(out, "run             {}", scene.settled_steps);
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "region          top block INF INF {} INF INF INF units box",
        num(scene.shake_y_min)
    );
    let _ = writeln!(out, "group           shaken region top");
    let _ = writeln!(out, "variable        shake equal {}", scene.shake_formula());
    let _ = writeln!(out, "fix             shake shaken gravity v_shake vector 1 0 0");
    let _ = writeln!(out, "variable        nshaken equal count(shaken)");
    let _ = writeln!(out, "variable        vxshaken equal vcm(shaken,x)");
    let _ = writeln!(
        out,
        "thermo_style    custom step atoms ke v_nshaken v_shake v_vxshaken cpu"
    );
    let _ = writeln!(out, "thermo_modify   lost error norm no");
    let _ = writeln!(
        out,
        "thermo          {}",
        PeerScene::thermo_interval(scene.shaken_steps)
    );
    let _ = writeln!(out, "run             {}", scene.shaken_steps);
    out
}

/// Returns the LAMMPS input script.
fn lammps_input(scene: &PeerScene) -> String {
    let contact = format!(
        "{} {} {} {} {} 1",
        num(scene.kn),
        num(scene.kt),
        num(scene.gamma_n),
        num(scene.gamma_t),
        num(scene.friction)
    );
    let mut out = header(scene, "LAMMPS");
    let _ = writeln!(out);
    let _ = writeln!(out, "units           si");
    let _ = writeln!(out, "dimension       3");
    let _ = writeln!(out, "atom_style      sphere");
    let _ = writeln!(out, "atom_modify     map array");
    let _ = writeln!(out, "boundary        p f f");
    let _ = writeln!(out, "newton          off");
    let _ = writeln!(out, "comm_modify     vel yes");
    let _ = writeln!(out, "processors      * 1 1");
    let _ = writeln!(out, "read_data       lammps.data");
    let _ = writeln!(out);
    let _ = writeln!(out, "neighbor        {} bin", num(scene.skin));
    let _ = writeln!(out, "neigh_modify    delay 0 every 1 check yes");
    let _ = writeln!(out, "pair_style      gran/hooke/history {contact}");
    let _ = writeln!(out, "pair_coeff      * *");
    let _ = writeln!(out, "timestep        {}", num(scene.dt));
    let _ = writeln!(out);
    let _ = writeln!(out, "fix             integrate all nve/sphere");
    let _ = writeln!(
        out,
        "fix             gravity all gravity {} vector 0 -1 0",
        num(scene.gravity)
    );
    let _ = writeln!(
        out,
        "fix             bed all wall/gran hooke/history {contact} yplane 0 NULL"
    );
    let _ = writeln!(
        out,
        "fix             sides all wall/gran hooke/history {contact} zplane 0 {}",
        num(scene.width)
    );
    let _ = writeln!(out);
    out.push_str(&runs(scene));
    out
}

/// Returns the LIGGGHTS input script.
fn liggghts_input(scene: &PeerScene) -> String {
    let wall = "wall/gran model hooke/stiffness tangential history primitive type 1";
    let mut out = header(scene, "LIGGGHTS");
    let _ = writeln!(out);
    let _ = writeln!(out, "units           si");
    let _ = writeln!(out, "dimension       3");
    let _ = writeln!(out, "atom_style      granular");
    let _ = writeln!(out, "atom_modify     map array");
    let _ = writeln!(out, "boundary        p f f");
    let _ = writeln!(out, "newton          off");
    let _ = writeln!(out, "communicate     single vel yes");
    let _ = writeln!(out, "processors      * 1 1");
    let _ = writeln!(out, "read_data       liggghts.data");
    let _ = writeln!(out);
    let _ = writeln!(out, "neighbor        {} bin", num(scene.skin));
    let _ = writeln!(out, "neigh_modify    delay 0 every 1 check yes");
    let properties = [
        ("kn", scene.kn),
        ("kt", scene.kt),
        ("gamman", scene.gamma_n),
        ("gammat", scene.gamma_t),
        ("coefficientFriction", scene.friction),
    ];
    for (name, value) in properties {
        let _ = writeln!(
            out,
            "fix             {name} all property/global {name} peratomtypepair 1 {}",
            num(value)
        );
    }
    let _ = writeln!(out, "pair_style      gran model hooke/stiffness tangential history");
    let _ = writeln!(out, "pair_coeff      * *");
    let _ = writeln!(out, "timestep        {}", num(scene.dt));
    let _ = writeln!(out);
    let _ = writeln!(out, "fix             integrate all nve/sphere");
    let _ = writeln!(
        out,
        "fix             gravity all gravity {} vector 0 -1 0",
        num(scene.gravity)
    );
    let _ = writeln!(out, "fix             bed all {wall} yplane 0");
    let _ = writeln!(out, "fix             side_lo all {wall} zplane 0");
    let _ = writeln!(out, "fix             side_hi all {wall} zplane {}", num(scene.width));
    let _ = writeln!(out);
    out.push_str(&runs(scene));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Returns a small scene of three spheres, one of each diameter class of the reference scene.
    fn small_scene() -> PeerScene {
        PeerScene {
            positions: vec![[0.01, 0.003, 0.05], [0.305, 0.02, 0.02], [0.15, 0.05, 0.08]],
            diameters: vec![0.00515, 0.00988, 0.0156],
            density: 1318.0,
            length: 0.31,
            width: 0.1,
            height: 0.3,
            gravity: 9.81 * (1.0 - 1000.0 / 1318.0),
            kn: 200.0,
            kt: 76.9,
            gamma_n: 3700.0,
            gamma_t: 1850.0,
            friction: 0.4,
            dt: 1e-4,
            skin: 0.002,
            settled_steps: 20_000,
            shaken_steps: 20_000,
            shake_amplitude: 0.3 * 9.81,
            shake_period: 0.5,
            shake_y_min: 0.04,
        }
    }

    #[test]
    fn parses_lammps_and_liggghts_loop_time_lines() {
        let log = "\
Step Atoms KinEng CPU 
   20000     9350 1.2e-07 0 
   40000     9350 3.4e-03 31.61 
Loop time of 31.6143 on 2 procs for 20000 steps with 9350 atoms

Performance: 5.466 tau/day, 632.624 timesteps/s
99.6% CPU use with 2 MPI tasks x no OpenMP threads
Loop time of 28.5 on 1 procs for 20000 steps with 9350 atoms, finish time Tue Dec 15 01:02:05 2026
Loop time of nonsense on 1 procs for 20000 steps with 9350 atoms
";
        let times = parse_loop_times(log);
        assert_eq!(times.len(), 2);
        assert_eq!(
            times[0],
            LoopTime {
                seconds: 31.6143,
                procs: 2,
                steps: 20_000,
                atoms: 9350
            }
        );
        assert!((times[0].ns_per_particle_step() - 31.6143 / (20_000.0 * 9350.0) * 1e9).abs() < 1e-9);
        assert!((times[0].ns_per_particle_step() - 169.06).abs() < 0.01);
        assert_eq!(
            times[1],
            LoopTime {
                seconds: 28.5,
                procs: 1,
                steps: 20_000,
                atoms: 9350
            }
        );
        assert!(parse_loop_times("no timing here\n").is_empty());
    }

    #[test]
    fn zero_steps_give_nan() {
        let t = LoopTime {
            seconds: 0.0,
            procs: 1,
            steps: 0,
            atoms: 10,
        };
        assert!(t.ns_per_particle_step().is_nan());
    }

    /// Checks a data file: its atom count, box and one `id type diameter density x y z` line per particle.
    fn check_data_file(text: &str, scene: &PeerScene) {
        let lines: Vec<&str> = text.lines().collect();
        assert!(lines.contains(&"3 atoms"));
        assert!(lines.contains(&"1 atom types"));
        assert!(lines.contains(&"0 0.31 xlo xhi"));
        assert!(lines.contains(&"0 0.3 ylo yhi"));
        assert!(lines.contains(&"0 0.1 zlo zhi"));
        let atoms_at = lines
            .iter()
            .position(|l| l.starts_with("Atoms"))
            .expect("an Atoms section");
        let atom_lines: Vec<&str> = lines[atoms_at + 1..]
            .iter()
            .copied()
            .filter(|l| !l.trim().is_empty())
            .collect();
        assert_eq!(atom_lines.len(), scene.positions.len());
        for (i, line) in atom_lines.iter().enumerate() {
            let fields: Vec<&str> = line.split_whitespace().collect();
            assert_eq!(fields.len(), 7, "line {line:?}");
            assert_eq!(fields[0].parse::<usize>().unwrap(), i + 1);
            assert_eq!(fields[1], "1");
            let values: Vec<f64> = fields[2..].iter().map(|f| f.parse().unwrap()).collect();
            assert_eq!(values[0], scene.diameters[i]);
            assert_eq!(values[1], scene.density);
            assert_eq!(&values[2..], &scene.positions[i][..]);
        }
    }

    #[test]
    fn writes_data_files_with_one_line_per_particle() {
        let scene = small_scene();
        let dir = tempfile::tempdir().unwrap();
        write_lammps(&scene, dir.path()).unwrap();
        write_liggghts(&scene, dir.path()).unwrap();
        let lammps = std::fs::read_to_string(dir.path().join("lammps.data")).unwrap();
        let liggghts = std::fs::read_to_string(dir.path().join("liggghts.data")).unwrap();
        check_data_file(&lammps, &scene);
        check_data_file(&liggghts, &scene);
        assert!(lammps.contains("\nAtoms # sphere\n"));
        assert!(liggghts.contains("\nAtoms # granular\n"));
        assert!(lammps.contains("\n1 1 0.00515 1318 0.01 0.003 0.05\n"));
    }

    #[test]
    fn inputs_hold_two_runs_and_the_scene_parameters() {
        let scene = small_scene();
        let dir = tempfile::tempdir().unwrap();
        write_lammps(&scene, dir.path()).unwrap();
        write_liggghts(&scene, dir.path()).unwrap();
        for name in ["lammps.in", "liggghts.in"] {
            let text = std::fs::read_to_string(dir.path().join(name)).unwrap();
            let runs: Vec<&str> = text.lines().filter(|l| l.starts_with("run ")).collect();
            assert_eq!(runs, ["run             20000", "run             20000"], "{name}");
            assert!(text.contains("neighbor        0.002 bin\n"), "{name}");
            assert!(text.contains("neigh_modify    delay 0 every 1 check yes\n"), "{name}");
            assert!(text.contains("newton          off\n"), "{name}");
            assert!(text.contains("processors      * 1 1\n"), "{name}");
            assert!(text.contains("timestep        1e-4\n"), "{name}");
            assert!(
                text.contains("region          top block INF INF 0.04 INF INF INF units box\n"),
                "{name}"
            );
            assert!(
                text.contains("fix             shake shaken gravity v_shake vector 1 0 0\n"),
                "{name}"
            );
            assert!(text.contains("thermo          4000\n"), "{name}");
            assert!(!text.contains("NaN"), "{name}");
        }
        let lammps = std::fs::read_to_string(dir.path().join("lammps.in")).unwrap();
        assert!(lammps.contains("pair_style      gran/hooke/history 200 76.9 3700 1850 0.4 1\n"));
        assert!(lammps.contains("yplane 0 NULL\n"));
        assert!(lammps.contains("zplane 0 0.1\n"));
        let liggghts = std::fs::read_to_string(dir.path().join("liggghts.in")).unwrap();
        assert!(liggghts.contains("fix             kt all property/global kt peratomtypepair 1 76.9\n"));
        assert!(liggghts.contains("fix             side_hi all wall/gran model hooke/stiffness tangential history primitive type 1 zplane 0.1\n"));
    }

    #[test]
    fn shake_formula_is_zero_at_the_start_of_the_shaken_run_and_peaks_a_quarter_period_later() {
        let scene = small_scene();
        let formula = scene.shake_formula();
        let (amplitude, rest) = formula.split_once("*sin(").unwrap();
        let (phase, rest) = rest.split_once("*(step-").unwrap();
        let start: f64 = rest.trim_end_matches("))").parse().unwrap();
        let amplitude: f64 = amplitude.parse().unwrap();
        let phase: f64 = phase.parse().unwrap();
        let at = |step: f64| amplitude * (phase * (step - start)).sin();
        assert_eq!(start, 20_000.0);
        assert!(at(20_000.0).abs() < 1e-12);
        assert!((at(20_000.0 + 1250.0) - 0.3 * 9.81).abs() < 1e-9);
    }

    #[test]
    fn rejects_particles_outside_the_walls() {
        let mut scene = small_scene();
        scene.positions[1][2] = 0.1;
        let dir = tempfile::tempdir().unwrap();
        let err = write_lammps(&scene, dir.path()).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
        let mut scene = small_scene();
        scene.diameters.pop();
        assert!(write_liggghts(&scene, dir.path()).is_err());
    }

    #[test]
    fn wraps_x_into_the_periodic_box() {
        let mut scene = small_scene();
        scene.positions[0][0] = -0.01;
        let data = data_file(&scene, "sphere");
        let first = data.lines().find(|l| l.starts_with("1 1 ")).unwrap();
        let x: f64 = first.split_whitespace().nth(4).unwrap().parse().unwrap();
        assert!((x - 0.3).abs() < 1e-12);
    }
}
