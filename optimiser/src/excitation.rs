//! The floor motion: displacement `x` (m), velocity `v` (m/s) and acceleration `a`
//! (m/s²) at every communication point, the signals an FMU's inputs are bound to
//! (`--input NAME=SIGNAL`, or an FMU's default studies' bindings). A floor's settings are
//! given with it (`sine:a=0.025,d=0.8,v=6.38`) or by the study's `[floor]` defaults
//! ([`complete`]); the optimiser has no default amplitude, width, speed or height of its own.

use crate::road::{self, Road};
use crate::shaker::{self, Excited, Noise, Sweep, Tone};
use crate::table::{self, Table};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// A step's default rise time (s): short against a seat's periods, long against 1 ms steps.
pub const STEP_RISE: f64 = 0.005;
/// A random road's default speed (m/s) and seed.
pub const ROAD_SPEED: f64 = 20.0;
pub const ROAD_SEED: u64 = 1;

/// Serialises as data (a CSV floor with its samples, a road by its generator), for the
/// resolved study sent to workers ([`crate::resolved`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Excitation {
    /// No floor motion: for an FMU that needs none. No input may follow `x`, `v` or `a`.
    None,
    /// `x = a sin(ωt)`, `ω = πv/d`, for all `t ≥ 0`.
    Sine {
        a: f64,
        d: f64,
        v: f64,
    },
    /// One half sine: as `Sine` for `0 ≤ t ≤ d/v`, 0 after.
    Hump {
        a: f64,
        d: f64,
        v: f64,
    },
    /// Raised-cosine ramp to `height` (m) over `rise` (s).
    Step {
        height: f64,
        rise: f64,
    },
    /// An ISO 8608 random road profile driven at a constant speed.
    Road(Road),
    /// A sine at a frequency, a logarithmic sweep, band-limited noise ([`shaker`]).
    Tone(Tone),
    Sweep(Sweep),
    Noise(Noise),
    /// A table read from a CSV file: time (s), displacement (m) and, if given, velocity
    /// (m/s) and acceleration (m/s²), in columns the spec names; linear between the rows.
    Csv {
        path: PathBuf,
        t: Vec<f64>,
        x: Vec<f64>,
        v: Vec<f64>,
        a: Vec<f64>,
        v_derived: bool,
        a_derived: bool,
    },
}

#[derive(Debug, thiserror::Error)]
pub enum ExcitationError {
    #[error(
        "excitation \"{0}\" is not known: expected none, sine, hump, step, step:rise=SECONDS, \
         road:class=C,speed=20,seed=1, csv:FILE, sine:f=HZ,acc=M/S2, \
         sweep:f0=HZ,f1=HZ,rate=OCT/MIN,acc=M/S2 or noise:f0=HZ,f1=HZ,rms=M/S2"
    )]
    Unknown(String),
    #[error("excitation \"{spec}\": {what}")]
    Bad { spec: String, what: String },
    #[error("csv {path}: {what}")]
    Csv { path: String, what: String },
}

/// One of the floor's signals, or a constant: what an FMU input is bound to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Signal {
    /// Displacement (m).
    X,
    /// Velocity (m/s).
    V,
    /// Acceleration (m/s²).
    A,
    /// A value held for the whole run.
    Const(f64),
}

impl Signal {
    /// `x`, `v`, `a` or a finite number.
    pub fn parse(s: &str) -> Option<Signal> {
        match s.trim() {
            "x" => Some(Signal::X),
            "v" => Some(Signal::V),
            "a" => Some(Signal::A),
            n => n
                .parse()
                .ok()
                .filter(|c: &f64| c.is_finite())
                .map(Signal::Const),
        }
    }

    /// Whether it follows the excitation (it is not a constant).
    pub fn is_floor(self) -> bool {
        !matches!(self, Signal::Const(_))
    }
}

impl std::fmt::Display for Signal {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            Signal::X => write!(f, "x"),
            Signal::V => write!(f, "v"),
            Signal::A => write!(f, "a"),
            Signal::Const(c) => write!(f, "{c}"),
        }
    }
}

impl Excitation {
    /// `none`, `sine:a=0.025,d=0.8,v=6.38`, `hump:a=..,d=..,v=..`, `step:height=0.03`,
    /// `step:height=0.03,rise=0.01`, `road:class=C,speed=20,seed=1`, `road:gd=256e-6`,
    /// `csv:FILE,x=COLUMN[,v=COLUMN][,a=COLUMN]` (`v=NAME?`: that column where the file has
    /// it, else derived). A floor's defaults are filled in before
    /// ([`complete`]); what is still missing is refused, by name.
    pub fn parse(spec: &str) -> Result<Excitation, ExcitationError> {
        let (kind, args) = spec.split_once(':').unwrap_or((spec, ""));
        let bad = |what: String| ExcitationError::Bad {
            spec: spec.into(),
            what,
        };
        let pairs = || {
            args.split(',').filter(|s| !s.is_empty()).map(|kv| {
                kv.split_once('=')
                    .map(|(k, v)| (k.trim(), v.trim()))
                    .ok_or_else(|| bad(format!("\"{kv}\" is not KEY=VALUE")))
            })
        };
        match kind {
            "none" if args.is_empty() => Ok(Excitation::None),
            "none" => Err(bad("none has no settings".into())),
            "csv" => {
                if args.is_empty() {
                    return Err(bad("expected csv:FILE".into()));
                }
                let (file, columns) = csv_columns(args);
                let mut named = Columns::default();
                for (k, v) in columns {
                    let slot = match k {
                        "x" => &mut named.x,
                        "v" => &mut named.v,
                        _ => &mut named.a,
                    };
                    if v.is_empty() {
                        return Err(bad(format!("{k}= names no column")));
                    }
                    *slot = Some(v.to_string());
                }
                let Some(x) = named.x.clone() else {
                    return Err(bad(format!(
                        "no column named for the displacement: expected csv:{file},x=COLUMN                          (and v=COLUMN, a=COLUMN for the velocity and acceleration, if the                          file has them), or the study's [floor] csv = \"x=COLUMN\""
                    )));
                };
                if x.ends_with('?') {
                    return Err(bad(format!(
                        "x={x}: the displacement column cannot be optional"
                    )));
                }
                Excitation::from_csv(Path::new(file), &x, named.v.as_deref(), named.a.as_deref())
            }
            "road" => {
                let (mut class, mut gd, mut speed, mut seed) = (None, None, ROAD_SPEED, ROAD_SEED);
                for kv in pairs() {
                    let (k, val) = kv?;
                    match k {
                        "class" => {
                            let c = val.chars().next().filter(|_| val.chars().count() == 1);
                            let g = c.and_then(road::class_gd).ok_or_else(|| {
                                bad(format!(
                                    "class = \"{val}\": expected an ISO 8608 class A to H"
                                ))
                            })?;
                            class = c.map(|c| (c, g));
                        }
                        "gd" | "speed" => {
                            let v = val
                                .parse::<f64>()
                                .ok()
                                .filter(|v| v.is_finite() && *v > 0.0)
                                .ok_or_else(|| {
                                    bad(format!("{k} = \"{val}\": expected a finite number > 0"))
                                })?;
                            if k == "gd" {
                                gd = Some(v)
                            } else {
                                speed = v
                            }
                        }
                        "seed" => {
                            seed = val.parse().map_err(|_| {
                                bad(format!("seed = \"{val}\": expected a whole number >= 0"))
                            })?
                        }
                        _ => {
                            return Err(bad(format!(
                                "road has no setting \"{k}\" (it has class, gd, speed, seed)"
                            )))
                        }
                    }
                }
                let (class, gd) = match (class, gd) {
                    (Some((c, g)), None) => (Some(c), g),
                    (None, Some(g)) => (None, g),
                    (Some(_), Some(_)) => return Err(bad("give class or gd, not both".into())),
                    (None, None) => {
                        return Err(bad("expected class=A..H or gd=Gd(n0) in m³, e.g. \
                                        road:class=C,speed=20,seed=1"
                            .into()))
                    }
                };
                let r = Road::new(gd, class, speed, seed).map_err(|e| bad(e.to_string()))?;
                Ok(Excitation::Road(r))
            }
            "sine" | "sweep" | "noise"
                if kind != "sine"
                    || pairs().any(|kv| matches!(kv, Ok((k, _)) if k == "f" || k == "acc")) =>
            {
                let kv: Vec<(&str, &str)> = pairs().collect::<Result<_, _>>()?;
                Ok(match shaker::parse(kind, &kv).map_err(bad)? {
                    shaker::Parsed::Tone(t) => Excitation::Tone(t),
                    shaker::Parsed::Sweep(w) => Excitation::Sweep(w),
                    shaker::Parsed::Noise(n) => Excitation::Noise(n),
                })
            }
            "sine" | "hump" | "step" => {
                let (mut a, mut d, mut v, mut height, mut rise) =
                    (f64::NAN, f64::NAN, f64::NAN, f64::NAN, STEP_RISE);
                for kv in pairs() {
                    let (k, val) = kv?;
                    let val: f64 = val
                        .parse()
                        .map_err(|_| bad(format!("{k} = \"{val}\" is not a number")))?;
                    if !(val.is_finite() && val > 0.0) {
                        return Err(bad(format!("{k} = {val}: expected a finite value > 0")));
                    }
                    let slot = match (kind, k) {
                        ("sine" | "hump", "a") => &mut a,
                        ("sine" | "hump", "d") => &mut d,
                        ("sine" | "hump", "v") => &mut v,
                        ("step", "height") => &mut height,
                        ("step", "rise") => &mut rise,
                        _ => {
                            let keys = if kind == "step" {
                                "height, rise"
                            } else {
                                "a, d, v"
                            };
                            return Err(bad(format!(
                                "{kind} has no setting \"{k}\" (it has {keys})"
                            )));
                        }
                    };
                    *slot = val;
                }
                let missing: Vec<&str> = match kind {
                    "step" => [("height", height)].into_iter().collect::<Vec<_>>(),
                    _ => vec![("a", a), ("d", d), ("v", v)],
                }
                .into_iter()
                .filter(|(_, x)| x.is_nan())
                .map(|(k, _)| k)
                .collect();
                if !missing.is_empty() {
                    let example = if kind == "step" {
                        "step:height=0.02 (m; rise=S, default 0.005)"
                    } else {
                        "sine:a=0.025,d=0.8,v=6.38 (amplitude m, wavelength or hump width m, speed m/s)"
                    };
                    return Err(bad(format!(
                        "no {} given: expected {example}, or the study's [floor] {kind} = \"{}\"",
                        missing.join(", "),
                        missing
                            .iter()
                            .map(|k| format!("{k}=.."))
                            .collect::<Vec<_>>()
                            .join(",")
                    )));
                }
                Ok(match kind {
                    "sine" => Excitation::Sine { a, d, v },
                    "hump" => Excitation::Hump { a, d, v },
                    _ => Excitation::Step { height, rise },
                })
            }
            _ => Err(ExcitationError::Unknown(spec.into())),
        }
    }

    /// A CSV (read with the `csv` crate) with a header naming a `time` column (s), the
    /// displacement column `x` (m) and optionally the velocity `v` (m/s) and acceleration
    /// `a` (m/s²) columns; cells may be padded with spaces, blank lines and lines starting
    /// with `#` are skipped, and line numbers in messages count every line of the file. A
    /// missing velocity is derived from the displacement, a missing acceleration from the
    /// velocity, by central differences (one-sided at the ends).
    pub fn from_csv(
        path: &Path,
        x_col: &str,
        v_col: Option<&str>,
        a_col: Option<&str>,
    ) -> Result<Excitation, ExcitationError> {
        let err = |what: String| ExcitationError::Csv {
            path: path.display().to_string(),
            what,
        };
        let table = Table::read(path, &format!("time,{x_col}")).map_err(err)?;
        let header = &table.names;
        let col = |name: &str| {
            table
                .column(name)
                .ok_or_else(|| err(format!("no \"{name}\" column in the header {header:?}")))
        };
        let xi = col(x_col)?;
        // A name ending in `?` is used where the file has it (else derived).
        let optional = |name: Option<&str>| match name.map(|n| (n.strip_suffix('?'), n)) {
            None => Ok(None),
            Some((Some(n), _)) => Ok(table.column(n)),
            Some((None, n)) => col(n).map(Some),
        };
        let (vi, ai) = (optional(v_col)?, optional(a_col)?);
        let t = table.times().map_err(err)?;
        let x = table.values(xi).map_err(err)?;
        let given = |i: Option<usize>| i.map(|i| table.values(i)).transpose().map_err(err);
        let (v, a) = (given(vi)?, given(ai)?);
        let (v_derived, a_derived) = (v.is_none(), a.is_none());
        // Central differences inside, one-sided at the ends, refused where they overflow.
        let v = match v {
            Some(v) => v,
            None => table::derivative(&table, &t, &x, x_col).map_err(err)?,
        };
        let a = match a {
            Some(a) => a,
            None => table::derivative(
                &table,
                &t,
                &v,
                v_col.map_or("the derived velocity", |c| c.trim_end_matches('?')),
            )
            .map_err(err)?,
        };
        Ok(Excitation::Csv {
            path: path.to_path_buf(),
            t,
            x,
            v,
            a,
            v_derived,
            a_derived,
        })
    }

    /// `(x, v, a)` at time `t` (s).
    pub fn at(&self, t: f64) -> Result<(f64, f64, f64), ExcitationError> {
        Ok(match self {
            Excitation::None => (0.0, 0.0, 0.0),
            Excitation::Sine { a, d, v } => {
                let w = PI * v / d;
                let (s, c) = (w * t).sin_cos();
                (a * s, a * w * c, -a * w * w * s)
            }
            Excitation::Hump { a, d, v } => {
                let w = PI * v / d;
                if t <= d / v {
                    let (s, c) = (w * t).sin_cos();
                    (a * s, a * w * c, -a * w * w * s)
                } else {
                    (0.0, 0.0, 0.0)
                }
            }
            Excitation::Step { height, rise } => {
                if t < *rise {
                    let s = PI * t / rise;
                    (
                        height * (1.0 - s.cos()) / 2.0,
                        height * PI / (2.0 * rise) * s.sin(),
                        height * PI * PI / (2.0 * rise * rise) * s.cos(),
                    )
                } else {
                    (*height, 0.0, 0.0)
                }
            }
            Excitation::Road(r) => r.at(t),
            Excitation::Tone(s) => s.at(t),
            Excitation::Sweep(s) => s.at(t),
            Excitation::Noise(_) => {
                return Err(ExcitationError::Bad {
                    spec: "noise".into(),
                    what: "noise is defined on the run's grid only (its harmonics are k/T)".into(),
                })
            }
            Excitation::Csv {
                path,
                t: ts,
                x,
                v,
                a,
                ..
            } => {
                let (first, last) = (ts[0], ts[ts.len() - 1]);
                if t < first - 1e-12 || t > last + 1e-9 {
                    return Err(ExcitationError::Csv {
                        path: path.display().to_string(),
                        what: format!(
                            "it covers {}..{} s (last time {} s), but the simulation needs \
                             t = {} s",
                            table::show(first),
                            table::show(last),
                            table::show(last),
                            table::show(t)
                        ),
                    });
                }
                let i = ts.partition_point(|&s| s <= t).clamp(1, ts.len() - 1);
                let f = ((t - ts[i - 1]) / (ts[i] - ts[i - 1])).clamp(0.0, 1.0);
                let lerp = |y: &[f64]| y[i - 1] + f * (y[i] - y[i - 1]);
                (lerp(x), lerp(v), lerp(a))
            }
        })
    }

    /// Its kind: `none`, `sine`, `hump`, `step`, `road` or `csv`.
    pub fn name(&self) -> &'static str {
        match self {
            Excitation::None => "none",
            Excitation::Sine { .. } => "sine",
            Excitation::Hump { .. } => "hump",
            Excitation::Step { .. } => "step",
            Excitation::Road(_) => "road",
            Excitation::Csv { .. } => "csv",
            Excitation::Tone(_) => "sine",
            Excitation::Sweep(_) => "sweep",
            Excitation::Noise(_) => "noise",
        }
    }

    /// The name of a study on it (and of its result files): the kind, the class for a road
    /// (`road-C`), the file's stem for a CSV (`csv:data/bump.csv` is `bump`).
    pub fn study_name(&self) -> String {
        match self {
            Excitation::Road(Road { class: Some(c), .. }) => format!("road-{c}"),
            Excitation::Csv { path, .. } => path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .filter(|s| !s.is_empty())
                .unwrap_or_else(|| "csv".into()),
            e => e.name().into(),
        }
    }

    /// The time of a CSV's last row (s); `None` for excitations defined for all `t`.
    pub fn last_time(&self) -> Option<f64> {
        match self {
            Excitation::Csv { t, .. } => t.last().copied(),
            _ => None,
        }
    }

    /// What it is, with its numbers.
    pub fn describe(&self) -> String {
        match self {
            Excitation::None => "none: no floor motion".into(),
            Excitation::Sine { a, d, v } => format!(
                "sine: x = {a} sin({:.4} t) m (A = {a} m, D = {d} m, V = {v} m/s)",
                PI * v / d
            ),
            Excitation::Hump { a, d, v } => format!(
                "hump: one half sine of {a} m over {:.4} s (D = {d} m, V = {v} m/s)",
                d / v
            ),
            Excitation::Step { height, rise } => {
                format!("step: {height} m, raised-cosine rise over {rise} s")
            }
            Excitation::Road(r) => r.describe(),
            Excitation::Tone(s) => s.describe(),
            Excitation::Sweep(s) => s.describe(),
            Excitation::Noise(n) => n.describe(),
            Excitation::Csv {
                path,
                v_derived,
                a_derived,
                ..
            } => {
                let derived = match (v_derived, a_derived) {
                    (true, true) => " (v derived from x and a from v by finite differences)",
                    (true, false) => " (v derived from x by finite differences)",
                    (false, true) => " (a derived from v by finite differences)",
                    (false, false) => "",
                };
                format!("csv: {}{derived}", path.display())
            }
        }
    }
}

/// The columns a CSV floor's spec names.
#[derive(Default)]
struct Columns {
    x: Option<String>,
    v: Option<String>,
    a: Option<String>,
}

/// `FILE,x=COL,v=COL,a=COL` as the file and its column settings: the trailing `,KEY=VALUE`
/// pieces with a key `x`, `v` or `a` (so a file name may hold commas of its own).
fn csv_columns(args: &str) -> (&str, Vec<(&str, &str)>) {
    let mut file = args;
    let mut columns = vec![];
    while let Some((head, tail)) = file.rsplit_once(',') {
        match tail.split_once('=') {
            Some((k, v)) if matches!(k.trim(), "x" | "v" | "a") => {
                columns.push((k.trim(), v.trim()));
                file = head;
            }
            _ => break,
        }
    }
    columns.reverse();
    (file, columns)
}

/// `spec` with the settings its floor takes by default added, those it does not give
/// itself: `defaults` maps a floor's kind (`sine`, `hump`, `step`, `csv`, `road`) to
/// `KEY=VALUE,...`, as a study file's or an FMU's `[floor]` table gives them. A sine at a
/// frequency (`sine:f=..`) takes no sine defaults.
pub fn complete(spec: &str, defaults: &std::collections::BTreeMap<String, String>) -> String {
    let (kind, args) = spec.split_once(':').unwrap_or((spec, ""));
    let Some(more) = defaults.get(kind) else {
        return spec.to_string();
    };
    let keys = |args: &str| -> Vec<String> {
        let pairs: Vec<&str> = if kind == "csv" {
            csv_columns(args).1.into_iter().map(|(k, _)| k).collect()
        } else {
            args.split(',')
                .filter_map(|kv| kv.split_once('='))
                .map(|(k, _)| k.trim())
                .collect()
        };
        pairs.into_iter().map(String::from).collect()
    };
    let given = keys(args);
    if kind == "sine" && given.iter().any(|k| k == "f" || k == "acc") {
        return spec.to_string();
    }
    let added: Vec<&str> = more
        .split(',')
        .map(str::trim)
        .filter(|kv| {
            kv.split_once('=')
                .is_some_and(|(k, _)| !given.iter().any(|g| g == k.trim()))
        })
        .collect();
    if added.is_empty() {
        return spec.to_string();
    }
    if args.is_empty() {
        format!("{kind}:{}", added.join(","))
    } else {
        format!("{kind}:{args},{}", added.join(","))
    }
}

/// The floor at every communication point `t_k = k·h`, `k = 0..=n`, computed once per study
/// and shared by every evaluation.
#[derive(Clone, Debug)]
pub struct Floor {
    pub h: f64,
    /// Displacement (m).
    pub x: Vec<f64>,
    /// Velocity (m/s).
    pub v: Vec<f64>,
    /// Acceleration (m/s²), analytic where the excitation has a formula.
    pub a: Vec<f64>,
    /// Slopes of `x`, `v`, `a` over each step (first-order hold between the samples), handed
    /// to FMUs that can interpolate their inputs.
    pub dx: Vec<f64>,
    pub dv: Vec<f64>,
    pub da: Vec<f64>,
    /// What it excites, where known (frequency metrics check their frequencies against it).
    pub excited: Option<Excited>,
}

impl Floor {
    pub fn sample(e: &Excitation, stop_time: f64, h: f64) -> Result<Floor, ExcitationError> {
        let n = (stop_time / h).round() as usize;
        let (x, v, a) = match e {
            Excitation::Road(r) => {
                let nyquist = 0.5 / h;
                if r.max_frequency() >= nyquist {
                    return Err(ExcitationError::Bad {
                        spec: "road".into(),
                        what: format!(
                            "at {} m/s it has content up to {} Hz ({} cycles/m), at or above the \
                             Nyquist frequency {nyquist} Hz of --step {h} s: expected a smaller \
                             step or speed",
                            r.speed,
                            r.max_frequency(),
                            road::N_HI
                        ),
                    });
                }
                r.sample(h, n)
            }
            Excitation::Noise(noise) => {
                noise.sample(h, n).map_err(|what| ExcitationError::Bad {
                    spec: "noise".into(),
                    what,
                })?
            }
            _ => {
                let nyquist = 0.5 / h;
                let top = match e {
                    Excitation::Tone(s) => Some(s.f),
                    Excitation::Sweep(s) => Some(s.f1),
                    _ => None,
                };
                if let Some(f) = top.filter(|&f| f >= nyquist) {
                    return Err(ExcitationError::Bad {
                        spec: e.name().into(),
                        what: format!(
                            "{f} Hz is at or above the Nyquist frequency {nyquist} Hz of --step {h} s: \
                             expected a smaller step or a lower frequency"
                        ),
                    });
                }
                let (mut x, mut v, mut a) = (
                    Vec::with_capacity(n + 1),
                    Vec::with_capacity(n + 1),
                    Vec::with_capacity(n + 1),
                );
                for k in 0..=n {
                    let (xk, vk, ak) = e.at(k as f64 * h)?;
                    x.push(xk);
                    v.push(vk);
                    a.push(ak);
                }
                (x, v, a)
            }
        };
        let slope = |s: &[f64]| s.windows(2).map(|w| (w[1] - w[0]) / h).collect();
        let excited = match e {
            Excitation::Tone(s) => Some(Excited::Tone(s.f)),
            Excitation::Sweep(s) => Some(Excited::Sweep {
                f0: s.f0,
                f1: s.f1,
                octaves_per_s: s.octaves_per_s(),
                t1: s.t1(),
            }),
            Excitation::Noise(n) => Some(Excited::Band { f0: n.f0, f1: n.f1 }),
            Excitation::Road(r) => Some(Excited::Band {
                f0: r.speed * road::N_LO,
                f1: r.max_frequency(),
            }),
            Excitation::Sine { d, v, .. } => Some(Excited::Tone(v / (2.0 * d))),
            _ => None,
        };
        Ok(Floor {
            excited,
            h,
            dx: slope(&x),
            dv: slope(&v),
            da: slope(&a),
            x,
            v,
            a,
        })
    }

    /// Number of steps.
    pub fn steps(&self) -> usize {
        self.x.len() - 1
    }

    /// `signal` at communication point `k`.
    #[inline]
    pub fn value(&self, signal: Signal, k: usize) -> f64 {
        match signal {
            Signal::X => self.x[k],
            Signal::V => self.v[k],
            Signal::A => self.a[k],
            Signal::Const(c) => c,
        }
    }

    /// The slope of `signal` over step `k` (from `t_k` to `t_k+1`): 0 for a constant.
    #[inline]
    pub fn slope(&self, signal: Signal, k: usize) -> f64 {
        match signal {
            Signal::X => self.dx[k],
            Signal::V => self.dv[k],
            Signal::A => self.da[k],
            Signal::Const(_) => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sine road's settings for the tests (m, m, m/s).
    const A: f64 = 0.025;
    const D: f64 = 0.8;
    const V: f64 = 6.38;
    const SINE: &str = "sine:a=0.025,d=0.8,v=6.38";
    const HUMP: &str = "hump:a=0.025,d=0.8,v=6.38";

    #[test]
    fn shapes() {
        let s = Excitation::parse(SINE).unwrap();
        let w = PI * V / D;
        assert_eq!(s.at(0.0).unwrap(), (0.0, A * w, 0.0));
        let t = 0.013;
        let (x, _, a) = s.at(t).unwrap();
        assert!((a + w * w * x).abs() < 1e-12);
        let h = Excitation::parse(HUMP).unwrap();
        assert_eq!(h.at(D / V + 1e-6).unwrap(), (0.0, 0.0, 0.0));
        let st = Excitation::parse("step:height=0.02,rise=0.01").unwrap();
        assert_eq!(st.at(0.0).unwrap().0, 0.0);
        assert_eq!(st.at(0.0).unwrap().1, 0.0);
        // a = h π² / (2 τ²) cos(π t/τ): 0.02 π² / 2e-4 at t = 0, 0 at mid-rise.
        assert!((st.at(0.0).unwrap().2 - 0.02 * PI * PI / 2e-4).abs() < 1e-9);
        let (x, v, a) = st.at(0.005).unwrap();
        assert!((x - 0.01).abs() < 1e-15 && (v - 0.02 * PI / 0.02).abs() < 1e-12);
        assert!(a.abs() < 1e-9);
        assert_eq!(st.at(0.02).unwrap(), (0.02, 0.0, 0.0));
        assert_eq!(
            Excitation::parse("none").unwrap().at(1.0).unwrap(),
            (0.0, 0.0, 0.0)
        );
    }

    #[test]
    fn acceleration_is_the_derivative_of_velocity() {
        let e = 1e-6;
        for spec in ["sine:a=0.03,d=0.5,v=9", HUMP, "step:height=0.02,rise=0.02"] {
            let exc = Excitation::parse(spec).unwrap();
            for t in [0.004, 0.011, 0.037] {
                let (_, vm, _) = exc.at(t - e).unwrap();
                let (_, vp, _) = exc.at(t + e).unwrap();
                let a = exc.at(t).unwrap().2;
                let fd = (vp - vm) / (2.0 * e);
                assert!(
                    (fd - a).abs() < 1e-5 * a.abs().max(1.0),
                    "{spec} {t}: {fd} {a}"
                );
            }
        }
    }

    #[test]
    fn bad_specs_say_what_is_wrong() {
        let e = Excitation::parse("square").unwrap_err().to_string();
        assert!(e.contains("\"square\" is not known"), "{e}");
        let e = Excitation::parse("step:height=0.02,rise=-1")
            .unwrap_err()
            .to_string();
        assert!(e.contains("rise = -1"), "{e}");
        let e = Excitation::parse("sine:rise=1").unwrap_err().to_string();
        assert!(
            e.contains("sine has no setting \"rise\" (it has a, d, v)"),
            "{e}"
        );
        for (spec, words) in [
            ("road", "expected class=A..H or gd="),
            (
                "road:class=J",
                "class = \"J\": expected an ISO 8608 class A to H",
            ),
            ("road:class=C,gd=1e-4", "class or gd, not both"),
            ("road:class=C,speed=-3", "speed = \"-3\""),
            ("road:class=C,seed=1.5", "seed = \"1.5\""),
            ("road:class=C,v=3", "road has no setting \"v\""),
            ("none:x=1", "none has no settings"),
        ] {
            let e = Excitation::parse(spec).unwrap_err().to_string();
            assert!(e.contains(words), "{spec}: {e}");
        }
    }

    #[test]
    fn roads_parse_and_name_their_studies() {
        let r = Excitation::parse("road:class=D,speed=15,seed=4").unwrap();
        let Excitation::Road(road) = &r else {
            panic!("{r:?}")
        };
        assert_eq!((road.gd0, road.speed, road.seed), (1024e-6, 15.0, 4));
        assert_eq!(r.study_name(), "road-D");
        let g = Excitation::parse("road:gd=3e-5").unwrap();
        assert_eq!(g.study_name(), "road");
        let Excitation::Road(road) = &g else { panic!() };
        assert_eq!(
            (road.gd0, road.speed, road.seed),
            (3e-5, ROAD_SPEED, ROAD_SEED)
        );
        // Too fast for the step: 2.83 cycles/m at 200 m/s is 566 Hz, above 500 Hz at 1 ms.
        let fast = Excitation::parse("road:class=A,speed=200").unwrap();
        let e = Floor::sample(&fast, 1.0, 1e-3).unwrap_err().to_string();
        assert!(e.contains("Nyquist"), "{e}");
    }

    #[test]
    fn the_floor_holds_every_signal_and_its_slopes() {
        let e = Excitation::parse(SINE).unwrap();
        let f = Floor::sample(&e, 0.1, 0.01).unwrap();
        assert_eq!(f.steps(), 10);
        for k in 0..10 {
            let (x, v, a) = e.at(k as f64 * 0.01).unwrap();
            assert_eq!((f.x[k], f.v[k], f.a[k]), (x, v, a));
            assert_eq!(f.value(Signal::A, k), a);
            assert_eq!(f.slope(Signal::A, k), (f.a[k + 1] - f.a[k]) / 0.01);
            assert_eq!(f.slope(Signal::X, k), (f.x[k + 1] - f.x[k]) / 0.01);
            assert_eq!(f.value(Signal::Const(2.5), k), 2.5);
            assert_eq!(f.slope(Signal::Const(2.5), k), 0.0);
        }
        assert_eq!(Signal::parse("v"), Some(Signal::V));
        assert_eq!(Signal::parse(" -1.5e-3 "), Some(Signal::Const(-1.5e-3)));
        assert_eq!(Signal::parse("y"), None);
        assert_eq!(Signal::parse("inf"), None);
    }

    #[test]
    fn csv_with_and_without_velocity() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("floor.csv");
        std::fs::write(&p, "time,x_b\n0,0\n1,0.1\n2,0.4\n").unwrap();
        let e = Excitation::from_csv(&p, "x_b", None, None).unwrap();
        assert!(e.describe().contains("derived"));
        assert_eq!(e.at(0.5).unwrap().0, 0.05);
        assert!((e.at(1.0).unwrap().1 - 0.2).abs() < 1e-12);
        // v = 0.1, 0.2, 0.3 by central differences, so a = 0.1 throughout.
        assert!((e.at(1.5).unwrap().2 - 0.1).abs() < 1e-12);
        assert_eq!(e.last_time(), Some(2.0));
        assert_eq!(e.study_name(), "floor");
        let msg = e.at(3.0).unwrap_err().to_string();
        assert!(
            msg.contains("covers 0..2 s") && msg.contains("t = 3"),
            "{msg}"
        );
        std::fs::write(&p, "time,x_b,v_b\n0,0,1\n1,1,x\n").unwrap();
        let msg = Excitation::from_csv(&p, "x_b", Some("v_b"), None)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("line 3: v_b = \"x\""), "{msg}");
    }

    #[test]
    fn csv_line_numbers_count_blank_and_comment_lines() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("gaps.csv");
        std::fs::write(
            &p,
            "# a floor\n\ntime, x_b, v_b, a_b\n0, 0, 0, 1\n\n1, 0.5, 1, 1\n  \n\n2, 2, 2, oops\n",
        )
        .unwrap();
        let msg = Excitation::from_csv(&p, "x_b", Some("v_b"), Some("a_b"))
            .unwrap_err()
            .to_string();
        assert!(msg.contains("line 9: a_b = \"oops\""), "{msg}");
        std::fs::write(&p, "\ntime,x_b\n0,0\n\n0,1\n").unwrap();
        let msg = Excitation::from_csv(&p, "x_b", None, None)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("line 5: time 0 does not increase"), "{msg}");
        std::fs::write(&p, "time,x_b\r\n\r\n0,0\r\n# note\r\n\r\n1,z\r\n").unwrap();
        let msg = Excitation::from_csv(&p, "x_b", None, None)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("line 6: x_b = \"z\""), "{msg}");
        std::fs::write(&p, "time,x_b\n0,0\n\n1\n").unwrap();
        let msg = Excitation::from_csv(&p, "x_b", None, None)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("line 4: no x_b value"), "{msg}");
        std::fs::write(&p, "time,x_b,v_b,a_b\n0,0,0,1\n\n1,0.5,1,3\n").unwrap();
        let e = Excitation::from_csv(&p, "x_b", Some("v_b"), Some("a_b")).unwrap();
        assert!(!e.describe().contains("derived"), "{}", e.describe());
        assert_eq!(e.at(0.5).unwrap(), (0.25, 0.5, 2.0));
        std::fs::write(&p, "").unwrap();
        let msg = Excitation::from_csv(&p, "x_b", None, None)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("it is empty"), "{msg}");
    }

    #[test]
    fn every_setting_of_the_shapes_is_read() {
        // sine: x = A sin(πV/D t) with A = 0.03 m, D = 0.5 m, V = 9 m/s.
        let s = Excitation::parse("sine:a=0.03,d=0.5,v=9").unwrap();
        let w = PI * 9.0 / 0.5;
        let (x, v, _) = s.at(0.01).unwrap();
        assert!((x - 0.03 * (w * 0.01).sin()).abs() < 1e-15, "{x}");
        assert!((v - 0.03 * w * (w * 0.01).cos()).abs() < 1e-13, "{v}");
        // hump: one half sine of 0.01 m over D/V = 0.4/5 = 0.08 s, its top at 0.04 s.
        let h = Excitation::parse("hump:a=0.01,d=0.4,v=5").unwrap();
        assert!((h.at(0.04).unwrap().0 - 0.01).abs() < 1e-15);
        assert!(h.at(0.079).unwrap().0 > 0.0);
        assert_eq!(h.at(0.081).unwrap(), (0.0, 0.0, 0.0));
        // step: 0.03 m, raised over 0.01 s: half way at 5 ms, whole after.
        let st = Excitation::parse("step:height=0.03,rise=0.01").unwrap();
        assert!((st.at(0.005).unwrap().0 - 0.015).abs() < 1e-15);
        assert_eq!(st.at(0.02).unwrap(), (0.03, 0.0, 0.0));
        assert_eq!(
            Excitation::parse("step:height=0.03")
                .unwrap()
                .at(1.0)
                .unwrap(),
            (0.03, 0.0, 0.0)
        );
        // Each setting belongs to its shapes.
        for (spec, words) in [
            (
                "step:a=1",
                "step has no setting \"a\" (it has height, rise)",
            ),
            ("hump:height=1", "hump has no setting \"height\""),
            ("sine:d=0", "d = 0: expected a finite value > 0"),
            (
                "road:class=C,speed=0",
                "speed = \"0\": expected a finite number > 0",
            ),
            ("road:gd=0", "gd = \"0\": expected a finite number > 0"),
        ] {
            let e = Excitation::parse(spec).unwrap_err().to_string();
            assert!(e.contains(words), "{spec}: {e}");
        }
    }

    #[test]
    fn a_floor_named_without_its_settings_is_refused_by_name_unless_defaults_give_them() {
        for (spec, words) in [
            ("sine", "no a, d, v given: expected sine:a="),
            ("hump:a=0.01", "no d, v given"),
            ("sine:a=0.01,v=3", "no d given"),
            ("step", "no height given: expected step:height="),
            ("step:rise=0.01", "no height given"),
        ] {
            let e = Excitation::parse(spec).unwrap_err().to_string();
            assert!(e.contains(words), "{spec}: {e}");
            assert!(
                e.contains("[floor]"),
                "{spec}: the study's defaults named: {e}"
            );
        }
        let floors: std::collections::BTreeMap<String, String> = [
            ("sine", "a=0.031,d=0.7,v=4.5"),
            ("step", "height=0.013, rise=0.002"),
            ("csv", "x=pos,v=vel"),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
        // The spec's own settings win, the rest are the defaults'.
        assert_eq!(complete("sine", &floors), "sine:a=0.031,d=0.7,v=4.5");
        assert_eq!(complete("sine:v=9", &floors), "sine:v=9,a=0.031,d=0.7");
        assert_eq!(
            Excitation::parse(&complete("sine:v=9", &floors)).unwrap(),
            Excitation::Sine {
                a: 0.031,
                d: 0.7,
                v: 9.0
            }
        );
        assert_eq!(
            Excitation::parse(&complete("step", &floors)).unwrap(),
            Excitation::Step {
                height: 0.013,
                rise: 0.002
            }
        );
        // No defaults for a hump, a road, nor for a sine at a frequency.
        assert_eq!(complete("hump", &floors), "hump");
        assert_eq!(complete("road:class=C", &floors), "road:class=C");
        assert_eq!(complete("sine:f=2,a=0.01", &floors), "sine:f=2,a=0.01");
        assert_eq!(complete("csv:a,b.csv", &floors), "csv:a,b.csv,x=pos,v=vel");
        assert_eq!(complete("csv:f.csv,x=z", &floors), "csv:f.csv,x=z,v=vel");
    }

    #[test]
    fn a_csv_floor_reads_the_columns_it_is_given_and_no_others() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("cols,1.csv");
        std::fs::write(&p, "time,pos,vel,other\n0,0,0.5,9\n1,0.25,0.75,9\n").unwrap();
        let spec = |cols: &str| format!("csv:{}{cols}", p.display());
        let e = Excitation::parse(&spec(",x=pos,v=vel")).unwrap();
        assert_eq!(e.at(0.5).unwrap(), (0.125, 0.625, 0.25));
        // Velocity derived when not named, even with a column of that name in the file.
        let e = Excitation::parse(&spec(",x=pos")).unwrap();
        assert!(
            e.describe().contains("v derived from x"),
            "{}",
            e.describe()
        );
        assert!((e.at(0.5).unwrap().1 - 0.25).abs() < 1e-12);
        // `?`: where the file has it.
        let e = Excitation::parse(&spec(",x=pos,v=vel?,a=acc?")).unwrap();
        assert_eq!(e.at(0.5).unwrap(), (0.125, 0.625, 0.25));
        assert!(
            e.describe().contains("a derived from v"),
            "{}",
            e.describe()
        );
        for (cols, words) in [
            ("", "no column named for the displacement: expected csv:"),
            (",v=vel", "no column named for the displacement"),
            (",x=height", "no \"height\" column in the header"),
            (",x=pos,a=acc", "no \"acc\" column in the header"),
            (",x=", "x= names no column"),
            (",x=pos?", "the displacement column cannot be optional"),
        ] {
            let e = Excitation::parse(&spec(cols)).unwrap_err().to_string();
            assert!(e.contains(words), "{cols}: {e}");
        }
    }

    #[test]
    fn a_csv_needs_two_rows_and_two_are_enough() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("two.csv");
        std::fs::write(&p, "time,x_b\n0,0\n0.5,0.1\n").unwrap();
        let e = Excitation::from_csv(&p, "x_b", None, None).unwrap();
        // One interval: v = 0.2 m/s by the one-sided difference at both ends, a = 0.
        assert_eq!(e.at(0.25).unwrap(), (0.05, 0.2, 0.0));
        std::fs::write(&p, "time,x_b\n0,0\n").unwrap();
        let msg = Excitation::from_csv(&p, "x_b", None, None)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("expected at least two rows"), "{msg}");
    }

    #[test]
    fn only_the_floors_own_signals_follow_it() {
        for s in [Signal::X, Signal::V, Signal::A] {
            assert!(s.is_floor(), "{s}");
        }
        for c in [0.0, -0.02, 1e3] {
            assert!(!Signal::Const(c).is_floor(), "{c}");
        }
    }

    /// The two refusals that rest on which signals follow the floor: an input bound to the
    /// floor when `--excitation none` has none, and a moving floor that drives no input of
    /// the FMU. Constants are always fine; nothing is bound that the study does not bind.
    #[test]
    fn a_floor_binding_without_a_floor_and_a_floor_that_drives_nothing_are_refused() {
        use crate::drive::{Binding, Drive};
        use crate::evaluate::bindings;
        use crate::fmu::ModelDescription;
        let seat =
            ModelDescription::parse(include_str!("../../modelDescription/modelDescription.xml"))
                .unwrap();
        let bind = |s: &str| Binding::parse(s).unwrap();
        let drive = |inputs: Vec<Binding>, floor: bool| Drive {
            inputs,
            set: vec![],
            floor,
        };
        for signal in ["x", "v", "a"] {
            let d = drive(vec![bind(&format!("x_b={signal}"))], false);
            let msg = d.check(&[]).unwrap_err();
            assert!(msg.contains("--excitation none has no floor"), "{msg}");
            assert!(bindings(&seat, &d, &[], "seat.fmu").is_err(), "{signal}");
        }
        // No floor: constants only.
        let d = drive(vec![bind("x_b=0.01")], false);
        let got = bindings(&seat, &d, &[], "seat.fmu").unwrap();
        assert_eq!(got.len(), 1, "{got:?}");
        assert_eq!(got[0].0.signal, Signal::Const(0.01));
        // A floor and no binding: nothing is bound by name, so the floor drives nothing.
        let msg = bindings(&seat, &drive(vec![], true), &[], "seat.fmu")
            .unwrap_err()
            .to_string();
        assert!(msg.contains("the floor drives no input"), "{msg}");
        // Bound as the seat's default studies bind them.
        let d = drive(vec![bind("x_b=x"), bind("v_b=v")], true);
        let got = bindings(&seat, &d, &[], "seat.fmu").unwrap();
        let signals: Vec<Signal> = got.iter().map(|(b, _)| b.signal).collect();
        assert_eq!(signals, [Signal::X, Signal::V]);
        // A floor whose every input is held at a number drives nothing.
        let d = drive(vec![bind("x_b=0"), bind("v_b=0")], true);
        let msg = bindings(&seat, &d, &[], "seat.fmu")
            .unwrap_err()
            .to_string();
        assert!(msg.contains("the floor drives no input"), "{msg}");
        assert!(msg.contains("x_b, v_b"), "the FMU's inputs listed: {msg}");
        // One of them following the floor is enough.
        let d = drive(vec![bind("x_b=0"), bind("v_b=v")], true);
        assert!(bindings(&seat, &d, &[], "seat.fmu").is_ok());
    }
}
