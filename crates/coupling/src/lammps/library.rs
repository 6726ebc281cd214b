//! LAMMPS's C library interface (`library.h` of LAMMPS 20220106), loaded at run time.
//!
//! The library is opened with `dlopen` (the `libloading` crate) rather than linked, so that
//! sheetflow builds and runs its built-in engine on a machine without LAMMPS. It is opened
//! with `RTLD_GLOBAL`: Open MPI loads its own components as plugins that resolve symbols of
//! `libmpi`, which must then be global. LAMMPS initialises MPI itself (`lammps_open_no_mpi`)
//! on the communicator the launcher (`mpirun`, `srun`) gives every process.

use libloading::os::unix::{Library, Symbol, RTLD_GLOBAL, RTLD_NOW};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::PathBuf;

/// The library's file name on the loader's path (Debian's `liblammps0`), unless
/// `SHEETFLOW_LIBLAMMPS` names the file.
pub const DEFAULT_LIBRARY: &str = "liblammps.so.0";

/// What went wrong with the LAMMPS library.
#[derive(Debug, thiserror::Error)]
pub enum LibraryError {
    /// The library could not be loaded.
    #[error(
        "cannot load the LAMMPS library {name}: {reason}. Install it with `bash scripts/install-lammps.sh` \
         (Debian's liblammps0), or set SHEETFLOW_LIBLAMMPS to its path"
    )]
    Load {
        /// The file asked for.
        name: String,
        /// The loader's message.
        reason: String,
    },
    /// LAMMPS refused a command or an input file.
    #[error("LAMMPS refused `{command}`: {message}")]
    Command {
        /// The command or input file.
        command: String,
        /// LAMMPS's error message.
        message: String,
    },
    /// A per-atom or global quantity LAMMPS does not have.
    #[error("LAMMPS has no {0} (a LAMMPS built without the GRANULAR package or atom_style sphere?)")]
    Missing(String),
}

/// `void (*)(void *ptr, int64_t timestep, int nlocal, int *ids, double **x, double **fexternal)`:
/// fix external's callback with 32-bit atom ids (LAMMPS's default `-DLAMMPS_SMALLBIG`).
pub type Callback = unsafe extern "C" fn(*mut c_void, i64, c_int, *mut c_int, *mut *mut f64, *mut *mut f64);

/// The functions of `library.h` this bridge calls.
struct Api {
    open_no_mpi: unsafe extern "C" fn(c_int, *mut *mut c_char, *mut *mut c_void) -> *mut c_void,
    close: unsafe extern "C" fn(*mut c_void),
    mpi_finalize: unsafe extern "C" fn(),
    file: unsafe extern "C" fn(*mut c_void, *const c_char),
    command: unsafe extern "C" fn(*mut c_void, *const c_char) -> *mut c_char,
    extract_setting: unsafe extern "C" fn(*mut c_void, *const c_char) -> c_int,
    extract_global: unsafe extern "C" fn(*mut c_void, *const c_char) -> *mut c_void,
    extract_atom: unsafe extern "C" fn(*mut c_void, *const c_char) -> *mut c_void,
    set_callback: unsafe extern "C" fn(*mut c_void, *const c_char, Callback, *mut c_void),
    has_error: unsafe extern "C" fn(*mut c_void) -> c_int,
    last_error: unsafe extern "C" fn(*mut c_void, *mut c_char, c_int) -> c_int,
}

/// One LAMMPS instance of this process (one MPI rank of the run).
pub struct Lammps {
    api: Api,
    handle: *mut c_void,
    /// Keeps the library loaded while the function pointers live.
    _library: Library,
}

/// The file the library is loaded from: `SHEETFLOW_LIBLAMMPS`, or [`DEFAULT_LIBRARY`].
pub fn library_path() -> PathBuf {
    std::env::var_os("SHEETFLOW_LIBLAMMPS").map_or_else(|| PathBuf::from(DEFAULT_LIBRARY), PathBuf::from)
}

/// Whether the LAMMPS library can be loaded here (it is then unloaded again).
pub fn available() -> Result<(), LibraryError> {
    load().map(|_| ())
}

fn load() -> Result<Library, LibraryError> {
    let path = library_path();
    // SAFETY: loading a shared library runs its initialisers; LAMMPS's are plain C++ statics.
    unsafe { Library::open(Some(&path), RTLD_NOW | RTLD_GLOBAL) }.map_err(|e| LibraryError::Load {
        name: path.display().to_string(),
        reason: e.to_string(),
    })
}

/// Looks up `name` in `library` as a function pointer of type `T`.
fn symbol<T: Copy>(library: &Library, name: &str) -> Result<T, LibraryError> {
    let cname = CString::new(name).expect("a symbol name has no NUL");
    // SAFETY: each symbol is looked up with the signature library.h declares for it.
    let s: Symbol<T> = unsafe { library.get(cname.as_bytes_with_nul()) }.map_err(|e| LibraryError::Load {
        name: library_path().display().to_string(),
        reason: format!("{name}: {e}"),
    })?;
    Ok(*s)
}

impl Lammps {
    /// Loads the library and opens an instance with the command-line `args` (for example
    /// `-log FILE -screen none`); LAMMPS initialises MPI where the launcher has not.
    pub fn open(args: &[&str]) -> Result<Self, LibraryError> {
        let library = load()?;
        let api = Api {
            open_no_mpi: symbol(&library, "lammps_open_no_mpi")?,
            close: symbol(&library, "lammps_close")?,
            mpi_finalize: symbol(&library, "lammps_mpi_finalize")?,
            file: symbol(&library, "lammps_file")?,
            command: symbol(&library, "lammps_command")?,
            extract_setting: symbol(&library, "lammps_extract_setting")?,
            extract_global: symbol(&library, "lammps_extract_global")?,
            extract_atom: symbol(&library, "lammps_extract_atom")?,
            set_callback: symbol(&library, "lammps_set_fix_external_callback")?,
            has_error: symbol(&library, "lammps_has_error")?,
            last_error: symbol(&library, "lammps_get_last_error_message")?,
        };
        let owned: Vec<CString> = std::iter::once("sheetflow")
            .chain(args.iter().copied())
            .map(|a| CString::new(a).expect("an argument has no NUL"))
            .collect();
        let mut argv: Vec<*mut c_char> = owned.iter().map(|a| a.as_ptr() as *mut c_char).collect();
        // SAFETY: argv holds argc valid C strings that outlive the call.
        let handle = unsafe { (api.open_no_mpi)(argv.len() as c_int, argv.as_mut_ptr(), std::ptr::null_mut()) };
        if handle.is_null() {
            return Err(LibraryError::Missing("instance (lammps_open_no_mpi gave none)".into()));
        }
        let this = Lammps {
            api,
            handle,
            _library: library,
        };
        if this.setting("tagint") != 4 {
            return Err(LibraryError::Missing(
                "32-bit atom ids (this LAMMPS was built with -DLAMMPS_BIGBIG; sheetflow's bridge takes the default \
                 -DLAMMPS_SMALLBIG)"
                    .into(),
            ));
        }
        Ok(this)
    }

    /// The error LAMMPS holds after `what`, if any.
    fn check(&self, what: &str) -> Result<(), LibraryError> {
        // SAFETY: the handle is live; the buffer is as long as said.
        unsafe {
            if (self.api.has_error)(self.handle) == 0 {
                return Ok(());
            }
            let mut buffer = vec![0 as c_char; 2048];
            (self.api.last_error)(self.handle, buffer.as_mut_ptr(), buffer.len() as c_int);
            let message = CStr::from_ptr(buffer.as_ptr()).to_string_lossy().trim().to_string();
            Err(LibraryError::Command {
                command: what.into(),
                message,
            })
        }
    }

    /// Runs one LAMMPS command (collective: every rank runs the same).
    pub fn command(&self, line: &str) -> Result<(), LibraryError> {
        let c = CString::new(line).expect("a command has no NUL");
        // SAFETY: the handle is live and the string valid for the call.
        unsafe { (self.api.command)(self.handle, c.as_ptr()) };
        self.check(line)
    }

    /// Runs an input file (collective).
    pub fn file(&self, path: &std::path::Path) -> Result<(), LibraryError> {
        let c = CString::new(path.display().to_string()).expect("a path has no NUL");
        // SAFETY: as for `command`.
        unsafe { (self.api.file)(self.handle, c.as_ptr()) };
        self.check(&format!("the input file {}", path.display()))
    }

    /// An integer setting (`nlocal`, `world_rank`, `world_size`, `tagint`, ...).
    pub fn setting(&self, name: &str) -> i32 {
        let c = CString::new(name).expect("a name has no NUL");
        // SAFETY: the handle is live.
        unsafe { (self.api.extract_setting)(self.handle, c.as_ptr()) }
    }

    /// A global `double` (`dt`, ...).
    pub fn global_f64(&self, name: &str) -> Result<f64, LibraryError> {
        let c = CString::new(name).expect("a name has no NUL");
        // SAFETY: the handle is live; LAMMPS documents `dt` and the box bounds as doubles.
        let p = unsafe { (self.api.extract_global)(self.handle, c.as_ptr()) } as *const f64;
        if p.is_null() {
            return Err(LibraryError::Missing(format!("global {name}")));
        }
        // SAFETY: non-null pointer to LAMMPS's double.
        Ok(unsafe { *p })
    }

    /// The current time step number.
    pub fn timestep(&self) -> i64 {
        let c = CString::new("ntimestep").expect("no NUL");
        // SAFETY: `ntimestep` is a bigint (int64_t) under -DLAMMPS_SMALLBIG.
        let p = unsafe { (self.api.extract_global)(self.handle, c.as_ptr()) } as *const i64;
        // SAFETY: LAMMPS always has its step counter.
        unsafe { *p }
    }

    /// The per-atom array `name` as rows of `width` doubles for the `n` local atoms
    /// (`x`, `v`, `f`, `omega`, `torque`: width 3; `rmass`, `radius`, `d_NAME`: width 1).
    ///
    /// # Safety
    ///
    /// The slice is LAMMPS's own array, not tied to `self`: the caller must not keep it
    /// across a LAMMPS command or step, which may move the arrays, nor hold two of the same
    /// name; and `width` must be the array's.
    pub unsafe fn atoms_f64<'a>(&self, name: &str, width: usize, n: usize) -> Result<&'a mut [f64], LibraryError> {
        let c = CString::new(name).expect("a name has no NUL");
        let p = (self.api.extract_atom)(self.handle, c.as_ptr());
        if p.is_null() {
            return Err(LibraryError::Missing(format!("per-atom {name}")));
        }
        if n == 0 {
            return Ok(&mut []);
        }
        let data = if width == 1 {
            p as *mut f64
        } else {
            // Per-atom vectors are double** whose rows are one contiguous block.
            *(p as *mut *mut f64)
        };
        Ok(std::slice::from_raw_parts_mut(data, width * n))
    }

    /// The per-atom integers `name` (`type`, `id`) of the `n` local atoms.
    ///
    /// # Safety
    ///
    /// As for [`Lammps::atoms_f64`].
    pub unsafe fn atoms_i32<'a>(&self, name: &str, n: usize) -> Result<&'a [i32], LibraryError> {
        let c = CString::new(name).expect("a name has no NUL");
        let p = (self.api.extract_atom)(self.handle, c.as_ptr());
        if p.is_null() {
            return Err(LibraryError::Missing(format!("per-atom {name}")));
        }
        Ok(if n == 0 {
            &[]
        } else {
            std::slice::from_raw_parts(p as *const i32, n)
        })
    }

    /// Registers `callback` with the `fix external ... pf/callback` of id `fix`; LAMMPS hands
    /// it `context` back on every call.
    ///
    /// # Safety
    ///
    /// `context` must stay valid for as long as LAMMPS may call back (until the next
    /// registration or the end of the instance).
    pub unsafe fn set_callback(&self, fix: &str, callback: Callback, context: *mut c_void) -> Result<(), LibraryError> {
        let c = CString::new(fix).expect("a fix id has no NUL");
        (self.api.set_callback)(self.handle, c.as_ptr(), callback, context);
        self.check(&format!("fix external {fix}'s callback"))
    }
}

impl Drop for Lammps {
    fn drop(&mut self) {
        // SAFETY: the handle is live and closed once; MPI is finalised after its last user.
        unsafe {
            (self.api.close)(self.handle);
            (self.api.mpi_finalize)();
        }
    }
}
