//! Everything the paper's own studies know (Abbas et al.): which studies are the paper's,
//! its published numbers (Tables 4 and 6) to print beside ours, its optimum to score on our
//! model, the outputs and segment names of its figures and their captions. Nothing else in
//! the optimiser names the seat; other FMUs and studies get generic results. Never used to
//! tune anything.

use crate::excitation::{Excitation, Signal};
use crate::expr::Window;
use crate::objective::Objective;
use crate::study::{Reference, Study};

/// The paper's objective (its Table 3 weights), as seat.fmu's default studies give it.
pub const OBJECTIVE: &str = "1.5*peak(a1) + 1.0*peak(ssws) + 1.1*peak(a_se)";

/// One input's published results.
#[derive(Clone, Copy, Debug)]
pub struct Published {
    /// The GA optimum (Table 4): `k_se` (N/m), `c_se` (N·s/m).
    pub k_se: f64,
    pub c_se: f64,
    /// Table 6, passive and GA: peak accelerations of segments 1..7 (m/s²), head first.
    pub accel_passive: [f64; 7],
    pub accel_ga: [f64; 7],
    /// Peak displacements of segments 1..7 (m).
    pub disp_passive: [f64; 7],
    pub disp_ga: [f64; 7],
    /// Peak seat suspension working space (m).
    pub ssws_passive: f64,
    pub ssws_ga: f64,
}

/// The "currently used" passive seat (Table 1/4).
pub const PASSIVE_K_SE: f64 = 19600.0;
pub const PASSIVE_C_SE: f64 = 2156.0;

pub const SINE: Published = Published {
    k_se: 5014.1,
    c_se: 55.5,
    accel_passive: [8.7921, 9.5130, 9.4904, 9.0757, 8.5633, 8.0331, 8.1329],
    accel_ga: [1.9141, 2.1174, 2.0662, 1.9775, 1.8685, 1.7533, 1.7729],
    disp_passive: [0.0198, 0.0196, 0.0207, 0.0202, 0.0196, 0.0189, 0.0188],
    disp_ga: [0.0096, 0.0095, 0.0100, 0.0098, 0.0096, 0.0093, 0.0090],
    ssws_passive: 0.0259,
    ssws_ga: 0.0056,
};

pub const STEP: Published = Published {
    k_se: 42934.0,
    c_se: 50.0,
    accel_passive: [
        21.3459, 23.5776, 12.7415, 11.5122, 10.8672, 11.1764, 83.6045,
    ],
    accel_ga: [6.2190, 6.0797, 6.0749, 5.7464, 5.4393, 5.1767, 7.4989],
    disp_passive: [0.0181, 0.0179, 0.0190, 0.0185, 0.0178, 0.0171, 0.0176],
    disp_ga: [0.0124, 0.0123, 0.0131, 0.0127, 0.0123, 0.0118, 0.0120],
    ssws_passive: 0.0280,
    ssws_ga: 0.0155,
};

/// The published results of a study, when it is one of the paper's own (its floor, its
/// objective and its parameters), so its numbers belong beside ours.
pub fn published(study: &Study) -> Option<&'static Published> {
    let paper =
        |spec: &str| Excitation::parse(spec).ok().as_ref() == Some(&study.simulation.excitation);
    let published = if paper("sine") {
        &SINE
    } else if paper("step") {
        &STEP
    } else {
        return None;
    };
    let own = Objective::parse(OBJECTIVE).ok().as_ref() == Some(&study.objective)
        && study
            .params
            .iter()
            .map(|p| p.name.as_str())
            .eq(["k_se", "c_se"])
        && study.simulation.set.is_empty()
        && study.simulation.window
            == Window {
                from: 0.0,
                to: study.simulation.stop_time,
            }
        && study.simulation.inputs.iter().all(|b| {
            (b.input == "x_b" && b.signal == Signal::X)
                || (b.input == "v_b" && b.signal == Signal::V)
        });
    own.then_some(published)
}

/// The paper's optimum as the study's reference point, for the paper's studies.
pub fn reference(study: &Study) -> Option<Reference> {
    published(study).map(|p| Reference {
        label: "the paper's GA optimum".into(),
        params: vec![p.k_se, p.c_se],
    })
}

/// The segments of the paper's figures, in its order: accelerations (Figs. 3, 5) and
/// displacements with the working space (Figs. 4, 6, 7).
pub const ACCELERATIONS: [&str; 8] = ["a1", "a2", "a3", "a4", "a5", "a6", "a7", "a_se"];
pub const DISPLACEMENTS: [&str; 8] = ["x1", "x2", "x3", "x4", "x5", "x6", "x7", "ssws"];

/// What an output of the paper's model is: its segment.
pub fn segment(output: &str) -> Option<&'static str> {
    Some(match output {
        "ssws" => "seat suspension working space",
        "a_se" | "x_se" => "seat",
        _ => match output.get(1..)? {
            "1" => "head and neck",
            "2" => "back",
            "3" => "upper torso",
            "4" => "thorax",
            "5" => "diaphragm",
            "6" => "abdomen",
            "7" => "thighs and pelvis",
            _ => return None,
        },
    })
}

/// A figure of the paper's: stem, title, the outputs it shows, and our caption citing it.
pub struct Figure {
    pub stem: &'static str,
    pub title: &'static str,
    pub outputs: &'static [&'static str],
    pub caption: String,
}

/// The paper's figures of time histories for a floor (`sine` or `step`).
pub fn figures(floor: &str) -> Vec<Figure> {
    let step = floor == "step";
    vec![
        Figure {
            stem: "accelerations",
            title: "Accelerations",
            outputs: &ACCELERATIONS,
            caption: format!(
                "Acceleration histories of the body segments and the seat, {floor} floor (the paper's Fig. {})",
                if step { 5 } else { 3 }
            ),
        },
        Figure {
            stem: "displacements",
            title: "Displacements",
            outputs: &DISPLACEMENTS,
            caption: format!(
                "Displacement histories and seat suspension working space, {floor} floor (the paper's Figs. {} and 7)",
                if step { 6 } else { 4 }
            ),
        },
    ]
}

impl Published {
    /// The paper's passive and GA values of an optimised parameter (Table 4).
    pub fn setting(&self, name: &str) -> Option<(f64, f64)> {
        match name {
            "k_se" => Some((PASSIVE_K_SE, self.k_se)),
            "c_se" => Some((PASSIVE_C_SE, self.c_se)),
            _ => None,
        }
    }

    /// The paper's value of a metric labelled like `peak(a1)`, passive and GA, where it
    /// published one.
    pub fn metric(&self, label: &str) -> Option<(f64, f64)> {
        let output = label.strip_prefix("peak(")?.strip_suffix(')')?;
        self.peak(output)
    }

    /// The paper's value of a `peak(output)` term, passive and GA, where it published one.
    pub fn peak(&self, output: &str) -> Option<(f64, f64)> {
        if output == "ssws" {
            return Some((self.ssws_passive, self.ssws_ga));
        }
        let (q, i) = output.split_at(1);
        let i: usize = i.parse().ok().filter(|i| (1..=7).contains(i))?;
        match q {
            "a" => Some((self.accel_passive[i - 1], self.accel_ga[i - 1])),
            "x" => Some((self.disp_passive[i - 1], self.disp_ga[i - 1])),
            _ => None,
        }
    }
}
