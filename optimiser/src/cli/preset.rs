//! An FMU's own default studies, and what to say when there are none.
//!
//! An FMU may carry its default studies in `resources/studies.toml`, in the study-file format
//! ([`super::flags::StudyFile`]): the parameters and bounds, objective, floors and input
//! bindings its authors mean it to be optimised with. They are the lowest layer of a
//! study's settings: a study file given with `--study` and the flags override them setting by
//! setting. An FMU without them, asked for no study, is refused with the parameters it offers
//! to tune and the outputs an objective may use ([`offer`]).

use super::flags::{OneOrMany, StudyFile};
use crate::fmu::{ArchiveLimits, Causality, Fmu, FmuError};
use std::io::Read;
use std::path::Path;

/// Where an FMU keeps its default studies.
pub const ENTRY: &str = "resources/studies.toml";

/// A preset is a short text file: anything larger is not one.
const MAX_PRESET: u64 = 1 << 20;

/// The text of the FMU's `resources/studies.toml`, `None` when it has none (an SSP, whose
/// settings name its components, has none of its own). Read from the archive directly, within
/// `limits` and a cap of 1 MiB, without unpacking anything.
pub fn read(fmu: &Path, limits: &ArchiveLimits) -> Result<Option<String>, String> {
    if crate::fmu::is_ssp(fmu) {
        return Ok(None);
    }
    // An FMU that cannot be opened or read as an archive is left to the unpacking, which
    // names what is wrong with it; here it just has no preset.
    let Ok(file) = std::fs::File::open(fmu) else {
        return Ok(None);
    };
    let Ok(mut zip) = zip::ZipArchive::new(std::io::BufReader::new(file)) else {
        return Ok(None);
    };
    if zip.len() > limits.entries {
        return Ok(None);
    }
    let Ok(entry) = zip.by_name(ENTRY) else {
        return Ok(None);
    };
    let cap = MAX_PRESET.min(limits.entry);
    let mut text = String::new();
    entry
        .take(cap + 1)
        .read_to_string(&mut text)
        .map_err(|e| format!("{}: {ENTRY}: {e} (expected UTF-8 TOML)", fmu.display()))?;
    if text.len() as u64 > cap {
        return Err(format!(
            "{}: {ENTRY} is larger than {cap} bytes: not a study file",
            fmu.display()
        ));
    }
    Ok(Some(text))
}

/// What the FMU offers a study: its Real parameters (with their start values and units) and
/// its Real outputs and calculated parameters, one indented line each, for a message that
/// asks for `--param` and `--objective`.
pub fn offer(fmu: &Path, limits: &ArchiveLimits) -> Result<String, FmuError> {
    let fmu = Fmu::open_with(fmu, limits)?;
    let md = &fmu.description;
    let list = |keep: &dyn Fn(Causality) -> bool, with_start: bool| -> String {
        let names: Vec<String> = md
            .variables
            .iter()
            .filter(|v| v.is_real && keep(v.causality))
            .map(|v| {
                let unit = v
                    .unit
                    .as_deref()
                    .map(|u| format!(" {u}"))
                    .unwrap_or_default();
                match (with_start, v.start) {
                    (true, Some(s)) => format!("{} (start {s}{unit})", v.name),
                    _ => v.name.clone(),
                }
            })
            .collect();
        if names.is_empty() {
            "none".into()
        } else {
            names.join(", ")
        }
    };
    Ok(format!(
        "\n  its Real parameters, for --param: {}\n  its Real outputs and calculated parameters, for --objective: {}",
        list(&|c| c == Causality::Parameter, true),
        list(
            &|c| matches!(c, Causality::Output | Causality::CalculatedParameter),
            false
        ),
    ))
}

/// The FMU's default studies as a study file, `None` when it has none. A preset names no FMU
/// (it is inside one) and no output folder (that is the user's).
pub fn load(fmu: &Path, limits: &ArchiveLimits) -> Result<Option<StudyFile>, String> {
    let Some(text) = read(fmu, limits)? else {
        return Ok(None);
    };
    let bad = |what: String| format!("{}: {ENTRY}: {what}", fmu.display());
    let preset: StudyFile =
        toml::from_str(&text).map_err(|e| bad(e.to_string().trim_end().into()))?;
    if preset.fmu.is_some() || preset.out.is_some() {
        return Err(bad(
            "names an FMU or an output folder; a preset gives only the study's settings".into(),
        ));
    }
    Ok(Some(preset))
}

/// `file` over `preset`, setting by setting (a setting of the study file wins, a table such
/// as `[ga]` as a whole), and the preset's input bindings apart: they are defaults, each
/// binding an input that neither the flags nor the study file bind, and only when the study
/// has a floor.
pub fn beneath(file: StudyFile, preset: StudyFile) -> (StudyFile, Vec<String>) {
    let defaults = preset.input.map(OneOrMany::into_vec).unwrap_or_default();
    let merged = StudyFile {
        fmu: file.fmu,
        params: file.params.or(preset.params),
        excitation: file.excitation.or(preset.excitation),
        input: file.input,
        set: file.set.or(preset.set),
        objective: file.objective.or(preset.objective),
        constraint: file.constraint.or(preset.constraint),
        nsga2: file.nsga2.or(preset.nsga2),
        hv_reference: file.hv_reference.or(preset.hv_reference),
        window: file.window.or(preset.window),
        stop_time: file.stop_time.or(preset.stop_time),
        step: file.step.or(preset.step),
        seed: file.seed.or(preset.seed),
        threads: file.threads.or(preset.threads),
        out: file.out,
        ga: file.ga.or(preset.ga),
        name: file.name,
        refine: file.refine.or(preset.refine),
        data: file.data,
        case: file.case.or(preset.case),
        frequency_response: file.frequency_response.or(preset.frequency_response),
        resolution: file.resolution.or(preset.resolution),
    };
    (merged, defaults)
}
