//! Why a run ends other than well, and the exit code of each: the one place that decides
//! them (0 done, 1 failed, 2 bad input, 3 every simulation of a study failed).

use crate::run::{InputError, StudyError};

/// Exit codes.
pub const EXIT_OK: u8 = 0;
/// Results could not be written.
pub const EXIT_FAILED: u8 = 1;
/// Bad input: flags, study file, FMU, names.
pub const EXIT_INPUT: u8 = 2;
/// Every simulation of a study failed (so it has no optimum); the other studies ran.
pub const EXIT_ALL_FAILED: u8 = 3;

/// What ended a run, or a study of it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Flags, study file, FMU or names that cannot work.
    #[error(transparent)]
    Input(#[from] InputError),
    /// Results, the report or stdout could not be written, or the workers not started.
    #[error("{0}")]
    Failed(String),
    /// Every simulation of a study failed; the run goes on with the other studies.
    #[error("{0}")]
    AllFailed(String),
}

impl Error {
    pub fn input(msg: impl Into<String>) -> Error {
        Error::Input(InputError(msg.into()))
    }

    pub fn failed(msg: impl Into<String>) -> Error {
        Error::Failed(msg.into())
    }

    /// The process's exit code for it.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Input(_) => EXIT_INPUT,
            Error::Failed(_) => EXIT_FAILED,
            Error::AllFailed(_) => EXIT_ALL_FAILED,
        }
    }

    /// Says it on stderr; its exit code.
    pub fn report(&self) -> u8 {
        eprintln!("optimiser: error: {self}");
        self.exit_code()
    }
}

impl From<StudyError> for Error {
    fn from(e: StudyError) -> Error {
        match e {
            StudyError::Input(e) => Error::Input(e),
            StudyError::AllFailed(m) => Error::AllFailed(m),
        }
    }
}
