//! One style table for the report: the colour of each design's curves and the marker of each
//! marked design, the same in the static figures (plotters) and in report.html (handed to its
//! script as data), so a design looks the same everywhere.

use plotters::style::RGBColor;
use serde::Serialize;

/// A marker's shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    Cross,
    Circle,
    Triangle,
}

/// How one kind of design is drawn.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Role {
    /// Curves, `#RRGGBB`.
    pub color: &'static str,
    /// The marker's colour.
    pub marker: &'static str,
    pub shape: Shape,
}

impl Role {
    pub fn rgb(&self) -> RGBColor {
        rgb(self.color)
    }

    pub fn marker_rgb(&self) -> RGBColor {
        rgb(self.marker)
    }
}

/// `#RRGGBB` as plotters' colour.
pub fn rgb(hex: &str) -> RGBColor {
    let h = |i: usize| {
        hex.get(i..i + 2)
            .and_then(|d| u8::from_str_radix(d, 16).ok())
            .unwrap_or(0)
    };
    RGBColor(h(1), h(3), h(5))
}

/// The optimum (for a front, its compromise).
pub const OPTIMUM: Role = Role {
    color: "#1E5FC8",
    marker: "#E31A1C",
    shape: Shape::Cross,
};
/// The passive design (the FMU's start values).
pub const PASSIVE: Role = Role {
    color: "#CD4628",
    marker: "#FF8C00",
    shape: Shape::Triangle,
};
/// The study's reference design (e.g. a published optimum).
pub const REFERENCE: Role = Role {
    color: "#B0209C",
    marker: "#B0209C",
    shape: Shape::Circle,
};
/// A design of the Pareto front picked in report.html.
pub const PICKED: Role = Role {
    color: "#1A9850",
    marker: "#1A9850",
    shape: Shape::Circle,
};
/// The Pareto front's points.
pub const FRONT: Role = Role {
    color: "#1E5FC8",
    marker: "#1E5FC8",
    shape: Shape::Circle,
};
/// The infeasible region of the objective map (drawn over the objective, partly opaque).
pub const INFEASIBLE: &str = "#787878";
/// Times outside the metrics' window.
pub const OUTSIDE: &str = "#E8E8E8";

/// The table as report.html's script reads it.
pub fn table() -> serde_json::Value {
    serde_json::json!({
        "optimum": OPTIMUM,
        "passive": PASSIVE,
        "reference": REFERENCE,
        "picked": PICKED,
        "front": FRONT,
        "infeasible": INFEASIBLE,
        "outside": OUTSIDE,
    })
}
