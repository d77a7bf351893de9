//! Loading any FMI 2.0 or FMI 3.0 Co-Simulation FMU: unpacking it safely, reading its model
//! description, loading its binary through the bindgen bindings of `fmi-sys` (its fmi2 or fmi3
//! module, as the description says), and driving instances. What
//! `--fmu` names is an [`Fmu`]: one FMU (a [`Unit`]) or an SSP 1.0 system of them
//! ([`system`]), which presents itself as one FMU whose variables are `component.variable`
//! and whose instance steps every component with its own master.

mod archive;
mod description;
mod fmi3;
mod instance;
pub mod linear;
mod logger;
pub mod system;

pub use archive::{ArchiveLimits, Cap};
pub use description::{Causality, ModelDescription, Variable, Version};
pub use instance::{CallError, UnitInstance};
pub use system::{System, SystemError};

use crate::scratch::ScratchDir;
use fmi_sys::fmi2::Fmi2Binding;
use std::path::{Path, PathBuf};

/// What can be wrong with an FMU file. Each message names the thing and what was expected.
#[derive(Debug, thiserror::Error)]
pub enum FmuError {
    #[error("cannot open it: {0}")]
    Open(#[source] std::io::Error),
    #[error("it is not a valid FMU (zip) archive: {0}")]
    Zip(#[from] zip::result::ZipError),
    #[error("archive entry \"{0}\" would be written outside the extraction folder; refusing to unpack it")]
    UnsafeEntry(String),
    #[error("archive entry \"{0}\" is a link or a special file, not a regular file or folder; refusing to unpack it")]
    SpecialEntry(String),
    #[error("it has {count} archive entries, more than the limit of {limit} (a bomb of small files?); refusing to unpack it")]
    TooManyEntries { count: usize, limit: usize },
    #[error("archive entry \"{entry}\" is larger than {}, {limit} bytes ({}): {}; refusing to unpack it", .cap.what(), human(*.limit), how_large(*.declared, *.written))]
    TooLarge {
        entry: String,
        cap: Cap,
        limit: u64,
        /// The size its header gives.
        declared: u64,
        /// Bytes written before it stopped (0: refused by its declared size).
        written: u64,
    },
    #[error("cannot unpack it: {0}")]
    Unpack(#[source] std::io::Error),
    #[error("it has no modelDescription.xml at the top of the archive")]
    NoModelDescription,
    #[error("its modelDescription.xml cannot be read: {0}")]
    ModelDescription(String),
    #[error("fmiVersion=\"{0}\": expected \"2.0\" or \"3.0\" (this optimiser drives FMI 2.0 and FMI 3.0 Co-Simulation FMUs)")]
    FmiVersion(String),
    #[error("modelIdentifier=\"{}\" is not a plain file name: expected a name without '/', '\\', '..' or NUL, which is not empty nor absolute (the binary loaded is binaries/<platform>/<modelIdentifier>{}); refusing to load it", .0.escape_debug(), std::env::consts::DLL_SUFFIX)]
    ModelIdentifier(String),
    #[error("{0}, no <CoSimulation> element: the optimiser imports Co-Simulation FMUs (FMI 2.0 or 3.0), which bring their own solver; importing Model Exchange, which needs the importer's solver, is not supported")]
    NotCoSimulation(String),
    #[error("it has no binary for this platform: expected {0}")]
    MissingBinary(String),
    #[error("cannot load its binary {path}: {reason}")]
    Load { path: String, reason: String },
    #[error("its binary does not export {0}, which {1} Co-Simulation requires")]
    MissingSymbol(&'static str, &'static str),
    #[error("{0}")]
    System(#[from] SystemError),
    #[error("component \"{component}\" ({source_file}): {error}")]
    Component {
        component: String,
        source_file: String,
        error: Box<FmuError>,
    },
    #[error("it has no {kind} \"{name}\" (the {kind}s of {model} are: {available})")]
    NoSuchVariable {
        kind: &'static str,
        name: String,
        model: String,
        available: String,
    },
}

/// The name of every unpacked FMU's temporary folder begins so.
pub const SCRATCH_PREFIX: &str = "optimiser-fmu-";

/// `1073741824` as `1 GiB`.
pub fn human(bytes: u64) -> String {
    let units = ["bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = bytes as f64;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < units.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{bytes} bytes")
    } else if v.fract() == 0.0 {
        format!("{v} {}", units[u])
    } else {
        format!("{v:.1} {}", units[u])
    }
}

fn how_large(declared: u64, written: u64) -> String {
    if written == 0 {
        format!("its header declares {declared} bytes")
    } else {
        format!("stopped after writing {written} bytes, though its header declares {declared}")
    }
}

/// `path` (absolute) as a `file://` URI (RFC 3986): every byte but the unreserved ones and
/// `/` percent-encoded, so spaces and names that are not UTF-8 reach the FMU intact.
pub fn file_uri(path: &Path) -> String {
    #[cfg(unix)]
    let bytes = std::os::unix::ffi::OsStrExt::as_bytes(path.as_os_str()).to_vec();
    #[cfg(not(unix))]
    let bytes = {
        let s = path.to_string_lossy().replace('\\', "/");
        // C:/x is file:///C:/x.
        if s.starts_with('/') {
            s
        } else {
            format!("/{s}")
        }
        .into_bytes()
    };
    let mut uri = String::from("file://");
    for b in bytes {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) || (cfg!(windows) && b == b':') {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

/// `binaries/<platform>` for this machine as FMI 2.0 and as FMI 3.0 name it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Platform {
    pub fmi2: &'static str,
    pub fmi3: &'static str,
}

impl Platform {
    fn of(self, version: Version) -> &'static str {
        match version {
            Version::Fmi2 => self.fmi2,
            Version::Fmi3 => self.fmi3,
        }
    }
}

fn platform_or_error() -> Result<Platform, FmuError> {
    platform()
        .ok_or_else(|| FmuError::MissingBinary(format!("a binary for {}", std::env::consts::OS)))
}

/// This machine's platform folders: FMI 2.0's names and FMI 3.0's `<arch>-<os>` tuples.
fn platform() -> Option<Platform> {
    let fmi2 = match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") | ("linux", "aarch64") => "linux64",
        ("linux", "x86") => "linux32",
        ("windows", "x86_64") => "win64",
        ("windows", "x86") => "win32",
        ("macos", _) => "darwin64",
        _ => return None,
    };
    let fmi3 = match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => "x86_64-linux",
        ("linux", "aarch64") => "aarch64-linux",
        ("linux", "x86") => "x86-linux",
        ("windows", "x86_64") => "x86_64-windows",
        ("windows", "x86") => "x86-windows",
        ("macos", "aarch64") => "aarch64-darwin",
        ("macos", _) => "x86_64-darwin",
        _ => return None,
    };
    Some(Platform { fmi2, fmi3 })
}

/// A loaded FMU: unpacked in a temporary folder (removed on drop) or in a system's, its
/// description, its library. Shared by all worker threads (`Sync`); instances are made on
/// each worker.
pub struct Unit {
    pub path: PathBuf,
    pub description: ModelDescription,
    /// The FMI version of its description and binary.
    pub version: Version,
    api: Apis,
    // Keeps the library loaded while `api`'s pointers are in use; dropped before `dir`.
    _lib: Library,
    dir: Folder,
}

/// The functions of a loaded binary, of the FMU's FMI version.
#[derive(Clone, Copy)]
pub(crate) enum Apis {
    Fmi2(Api),
    Fmi3(fmi3::Api3),
}

/// Held to keep the library loaded (and read by [`linear`] for Model Exchange). One per
/// loaded FMU, made once and never moved in a loop, so the larger variant is not boxed.
#[allow(dead_code, clippy::large_enum_variant)]
pub(crate) enum Library {
    Fmi2(Fmi2Binding),
    Fmi3(fmi3::Fmi3Binding),
}

/// Where an FMU is unpacked: its own temporary folder, or one inside a system's (removed
/// with it).
enum Folder {
    Own(ScratchDir),
    Within(PathBuf),
}

impl Folder {
    fn path(&self) -> &Path {
        match self {
            Folder::Own(d) => d.path(),
            Folder::Within(p) => p,
        }
    }
}

use fmi_sys::fmi2 as sys;

/// The FMI functions the optimiser calls, looked up once at load. Their types are spelled
/// here and assigned from the bindgen bindings, so a mismatch with the FMI headers fails the
/// build.
#[derive(Clone, Copy)]
pub(crate) struct Api {
    pub instantiate: unsafe extern "C" fn(
        sys::fmi2String,
        sys::fmi2Type,
        sys::fmi2String,
        sys::fmi2String,
        *const sys::fmi2CallbackFunctions,
        sys::fmi2Boolean,
        sys::fmi2Boolean,
    ) -> sys::fmi2Component,
    pub free_instance: unsafe extern "C" fn(sys::fmi2Component),
    pub setup_experiment: unsafe extern "C" fn(
        sys::fmi2Component,
        sys::fmi2Boolean,
        sys::fmi2Real,
        sys::fmi2Real,
        sys::fmi2Boolean,
        sys::fmi2Real,
    ) -> sys::fmi2Status,
    pub enter_initialization_mode: unsafe extern "C" fn(sys::fmi2Component) -> sys::fmi2Status,
    pub exit_initialization_mode: unsafe extern "C" fn(sys::fmi2Component) -> sys::fmi2Status,
    pub terminate: unsafe extern "C" fn(sys::fmi2Component) -> sys::fmi2Status,
    pub reset: unsafe extern "C" fn(sys::fmi2Component) -> sys::fmi2Status,
    pub set_real: unsafe extern "C" fn(
        sys::fmi2Component,
        *const sys::fmi2ValueReference,
        usize,
        *const sys::fmi2Real,
    ) -> sys::fmi2Status,
    pub get_real: unsafe extern "C" fn(
        sys::fmi2Component,
        *const sys::fmi2ValueReference,
        usize,
        *mut sys::fmi2Real,
    ) -> sys::fmi2Status,
    pub do_step: unsafe extern "C" fn(
        sys::fmi2Component,
        sys::fmi2Real,
        sys::fmi2Real,
        sys::fmi2Boolean,
    ) -> sys::fmi2Status,
    /// Only for FMUs that can interpolate inputs.
    pub set_real_input_derivatives: Option<
        unsafe extern "C" fn(
            sys::fmi2Component,
            *const sys::fmi2ValueReference,
            usize,
            *const sys::fmi2Integer,
            *const sys::fmi2Real,
        ) -> sys::fmi2Status,
    >,
}

impl Api {
    fn new(lib: &Fmi2Binding, interpolates: bool) -> Result<Api, FmuError> {
        macro_rules! get {
            ($f:ident) => {
                *lib.$f
                    .as_ref()
                    .map_err(|_| FmuError::MissingSymbol(stringify!($f), "FMI 2.0"))?
            };
        }
        let set_real_input_derivatives = if interpolates {
            Some(get!(fmi2SetRealInputDerivatives))
        } else {
            None
        };
        Ok(Api {
            instantiate: get!(fmi2Instantiate),
            free_instance: get!(fmi2FreeInstance),
            setup_experiment: get!(fmi2SetupExperiment),
            enter_initialization_mode: get!(fmi2EnterInitializationMode),
            exit_initialization_mode: get!(fmi2ExitInitializationMode),
            terminate: get!(fmi2Terminate),
            reset: get!(fmi2Reset),
            set_real: get!(fmi2SetReal),
            get_real: get!(fmi2GetReal),
            do_step: get!(fmi2DoStep),
            set_real_input_derivatives,
        })
    }
}

impl Unit {
    /// Opens the FMU at `path`: unpacks what a run needs within `limits` into a temporary
    /// folder `optimiser-fmu-…` (removed on drop), reads its description and loads its
    /// binary, once the model identifier naming it has been found to be a plain file name.
    pub fn open_with(path: &Path, limits: &ArchiveLimits) -> Result<Unit, FmuError> {
        let platform = platform_or_error()?;
        let dir = archive::unpack(path, platform, limits)?;
        Unit::load(path, Folder::Own(dir))
    }

    /// Opens the FMU at `path` unpacked into `dir`, a new folder inside a system's, within
    /// `limits`; also returns the bytes it unpacked.
    fn open_within(
        path: &Path,
        dir: PathBuf,
        limits: &ArchiveLimits,
    ) -> Result<(Unit, u64), FmuError> {
        let platform = platform_or_error()?;
        let done = archive::unpack_at(path, &dir, platform, limits)?;
        Ok((Unit::load(path, Folder::Within(dir))?, done.bytes))
    }

    fn load(path: &Path, dir: Folder) -> Result<Unit, FmuError> {
        let platform = platform_or_error()?;
        let md_path = dir.path().join("modelDescription.xml");
        let xml = std::fs::read_to_string(&md_path).map_err(|_| FmuError::NoModelDescription)?;
        let (version, description) = ModelDescription::parse_any(&xml)?;
        let rel = format!(
            "binaries/{}/{}{}",
            platform.of(version),
            description.model_identifier,
            std::env::consts::DLL_SUFFIX
        );
        let lib_path = dir.path().join(&rel);
        if !lib_path.is_file() {
            return Err(FmuError::MissingBinary(rel));
        }
        let load_error = |reason: String| FmuError::Load {
            path: rel.clone(),
            reason,
        };
        // SAFETY: loading a shared library runs its initialisers; an FMU's binary is trusted
        // code by the nature of FMI, as it is for every FMI master.
        let (api, lib) = match version {
            Version::Fmi2 => {
                let lib = unsafe { Fmi2Binding::new(&lib_path) }
                    .map_err(|e| load_error(e.to_string()))?;
                let api = Api::new(&lib, description.can_interpolate_inputs)?;
                (Apis::Fmi2(api), Library::Fmi2(lib))
            }
            Version::Fmi3 => {
                let lib = unsafe { fmi3::Fmi3Binding::new(&lib_path) }
                    .map_err(|e| load_error(e.to_string()))?;
                let api = fmi3::Api3::new(&lib)?;
                (Apis::Fmi3(api), Library::Fmi3(lib))
            }
        };
        Ok(Unit {
            path: path.to_path_buf(),
            description,
            version,
            api,
            _lib: lib,
            dir,
        })
    }

    pub(crate) fn api(&self) -> &Apis {
        &self.api
    }

    /// The unpacked FMU's folder (its `resources/` is handed to instances).
    pub fn dir(&self) -> &Path {
        self.dir.path()
    }
}

/// What `--fmu` names: one FMU, or an SSP system of FMUs (a file ending `.ssp`) that looks
/// like one to the rest of the optimiser: its variables are `component.variable`, an
/// instance holds one instance of every component and steps them with the system's master.
pub struct Fmu {
    pub path: PathBuf,
    pub description: ModelDescription,
    kind: Kind,
}

enum Kind {
    Unit(Box<Unit>),
    System(Box<System>),
}

/// Whether `path` names an SSP (by its extension, as SSP 1.0 gives it).
pub fn is_ssp(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ssp"))
}

impl Fmu {
    /// Opens the FMU or SSP at `path` within the default [`ArchiveLimits`].
    pub fn open(path: &Path) -> Result<Fmu, FmuError> {
        Fmu::open_with(path, &ArchiveLimits::default())
    }

    /// Opens the FMU at `path` ([`Unit::open_with`]), or the SSP system when it ends `.ssp`
    /// ([`System::open_with`]: the archive and every FMU in it within `limits` together).
    pub fn open_with(path: &Path, limits: &ArchiveLimits) -> Result<Fmu, FmuError> {
        if is_ssp(path) {
            let system = System::open_with(path, limits)?;
            Ok(Fmu {
                path: path.to_path_buf(),
                description: system.description.clone(),
                kind: Kind::System(Box::new(system)),
            })
        } else {
            let unit = Unit::open_with(path, limits)?;
            Ok(Fmu {
                path: path.to_path_buf(),
                description: unit.description.clone(),
                kind: Kind::Unit(Box::new(unit)),
            })
        }
    }

    /// The unpacked folder (a system's holds its FMUs' folders).
    pub fn dir(&self) -> &Path {
        match &self.kind {
            Kind::Unit(u) => u.dir(),
            Kind::System(s) => s.dir(),
        }
    }

    /// The system, when this is one.
    pub fn system(&self) -> Option<&System> {
        match &self.kind {
            Kind::System(s) => Some(s),
            Kind::Unit(_) => None,
        }
    }
}

/// An instance of an [`Fmu`]: of the one FMU, or of every component of a system, with the
/// calls of one FMU.
pub struct Instance<'a>(Inner<'a>);

enum Inner<'a> {
    Unit(UnitInstance<'a>),
    System(system::SystemInstance<'a>),
}

macro_rules! both {
    ($self:ident, $i:ident => $e:expr) => {
        match &mut $self.0 {
            Inner::Unit($i) => $e,
            Inner::System($i) => $e,
        }
    };
}

impl<'a> Instance<'a> {
    pub fn new(fmu: &'a Fmu, name: &str, echo_log: bool) -> Result<Instance<'a>, CallError> {
        Ok(Instance(match &fmu.kind {
            Kind::Unit(u) => Inner::Unit(UnitInstance::new(u, name, echo_log)?),
            Kind::System(s) => Inner::System(system::SystemInstance::new(s, name, echo_log)?),
        }))
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), CallError> {
        both!(self, i => i.setup_experiment(start, stop))
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        both!(self, i => i.enter_initialization_mode())
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        both!(self, i => i.exit_initialization_mode())
    }

    pub fn terminate(&mut self) -> Result<(), CallError> {
        both!(self, i => i.terminate())
    }

    pub fn reset(&mut self) -> Result<(), CallError> {
        both!(self, i => i.reset())
    }

    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), CallError> {
        both!(self, i => i.set_real(vrs, values))
    }

    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), CallError> {
        both!(self, i => i.get_real(vrs, values))
    }

    /// Derivatives of inputs (for a system, given to the components that can interpolate).
    #[inline]
    pub fn set_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<(), CallError> {
        both!(self, i => i.set_input_derivatives(vrs, orders, values))
    }

    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        both!(self, i => i.do_step(t, h))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn the_resource_location_is_a_percent_encoded_file_uri() {
        use std::os::unix::ffi::OsStrExt;
        let p = Path::new(std::ffi::OsStr::from_bytes(b"/tmp/a b/r\xffs%/x-y_z.~"));
        assert_eq!(file_uri(p), "file:///tmp/a%20b/r%FFs%25/x-y_z.~");
    }
}
