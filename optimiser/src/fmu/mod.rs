//! Loading any FMI 2.0 Co-Simulation FMU: unpacking it safely, reading its model description,
//! loading its binary through the bindgen bindings of `fmi-sys`, and driving instances.

mod archive;
mod description;
mod instance;
mod logger;

pub use description::{Causality, ModelDescription, Variable};
pub use instance::{CallError, Instance};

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
    #[error("cannot unpack it: {0}")]
    Unpack(#[source] std::io::Error),
    #[error("it has no modelDescription.xml at the top of the archive")]
    NoModelDescription,
    #[error("its modelDescription.xml cannot be read: {0}")]
    ModelDescription(String),
    #[error("fmiVersion=\"{0}\": expected \"2.0\" (this optimiser drives FMI 2.0 FMUs)")]
    FmiVersion(String),
    #[error("it has no <CoSimulation> element: expected an FMI 2.0 Co-Simulation FMU (Model Exchange is not supported)")]
    NotCoSimulation,
    #[error("it has no binary for this platform: expected {0}")]
    MissingBinary(String),
    #[error("cannot load its binary {path}: {reason}")]
    Load { path: String, reason: String },
    #[error("its binary does not export {0}, which FMI 2.0 Co-Simulation requires")]
    MissingSymbol(&'static str),
    #[error("it has no {kind} \"{name}\" (the {kind}s of {model} are: {available})")]
    NoSuchVariable {
        kind: &'static str,
        name: String,
        model: String,
        available: String,
    },
}

/// `binaries/<platform>` for this machine, as FMI 2.0 names them.
fn platform() -> Option<&'static str> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") | ("linux", "aarch64") => Some("linux64"),
        ("linux", "x86") => Some("linux32"),
        ("windows", "x86_64") => Some("win64"),
        ("windows", "x86") => Some("win32"),
        ("macos", _) => Some("darwin64"),
        _ => None,
    }
}

/// A loaded FMU: unpacked in a temporary folder (removed on drop), its description, its
/// library. Shared by all worker threads (`Sync`); instances are made on each worker.
pub struct Fmu {
    pub path: PathBuf,
    pub description: ModelDescription,
    lib: Fmi2Binding,
    dir: tempfile::TempDir,
}

/// The functions the optimiser calls; checked present at load.
const REQUIRED: [&str; 11] = [
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2SetReal",
    "fmi2GetReal",
    "fmi2DoStep",
    "fmi2SetRealInputDerivatives",
];

impl Fmu {
    pub fn open(path: &Path) -> Result<Fmu, FmuError> {
        let dir = archive::unpack(path)?;
        let md_path = dir.path().join("modelDescription.xml");
        let xml = std::fs::read_to_string(&md_path).map_err(|_| FmuError::NoModelDescription)?;
        let description = ModelDescription::parse(&xml)?;
        let platform = platform().ok_or_else(|| {
            FmuError::MissingBinary(format!("a binary for {}", std::env::consts::OS))
        })?;
        let rel = format!(
            "binaries/{platform}/{}{}",
            description.model_identifier,
            std::env::consts::DLL_SUFFIX
        );
        let lib_path = dir.path().join(&rel);
        if !lib_path.is_file() {
            return Err(FmuError::MissingBinary(rel));
        }
        // SAFETY: loading a shared library runs its initialisers; an FMU's binary is trusted
        // code by the nature of FMI, as it is for every FMI master.
        let lib = unsafe { Fmi2Binding::new(&lib_path) }.map_err(|e| FmuError::Load {
            path: rel.clone(),
            reason: e.to_string(),
        })?;
        let present = |name: &str| -> bool {
            match name {
                "fmi2Instantiate" => lib.fmi2Instantiate.is_ok(),
                "fmi2FreeInstance" => lib.fmi2FreeInstance.is_ok(),
                "fmi2SetupExperiment" => lib.fmi2SetupExperiment.is_ok(),
                "fmi2EnterInitializationMode" => lib.fmi2EnterInitializationMode.is_ok(),
                "fmi2ExitInitializationMode" => lib.fmi2ExitInitializationMode.is_ok(),
                "fmi2Terminate" => lib.fmi2Terminate.is_ok(),
                "fmi2Reset" => lib.fmi2Reset.is_ok(),
                "fmi2SetReal" => lib.fmi2SetReal.is_ok(),
                "fmi2GetReal" => lib.fmi2GetReal.is_ok(),
                "fmi2DoStep" => lib.fmi2DoStep.is_ok(),
                "fmi2SetRealInputDerivatives" => {
                    !description.can_interpolate_inputs || lib.fmi2SetRealInputDerivatives.is_ok()
                }
                _ => false,
            }
        };
        if let Some(missing) = REQUIRED.into_iter().find(|n| !present(n)) {
            return Err(FmuError::MissingSymbol(missing));
        }
        Ok(Fmu {
            path: path.to_path_buf(),
            description,
            lib,
            dir,
        })
    }

    /// The unpacked FMU's folder (its `resources/` is handed to instances).
    pub fn dir(&self) -> &Path {
        self.dir.path()
    }
}
