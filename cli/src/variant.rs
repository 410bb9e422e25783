//! How a law's torque reaches the robot in the comparisons of `gic safety`
//! and `gic contact`: the law itself, clipped, or in the safety layer.

use crate::plot::Style;

/// How a law's torque reaches the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variant {
    /// The law as it is.
    Plain,
    /// The law clipped by `gic::sim::Clipped`.
    Clip,
    /// The law in the safety layer.
    Safe,
}

impl Variant {
    /// Every variant, in table order.
    pub const ALL: [Variant; 3] = [Variant::Plain, Variant::Clip, Variant::Safe];

    /// The name in the outputs.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Plain => "plain",
            Variant::Clip => "clip",
            Variant::Safe => "safe",
        }
    }

    /// The line style in the error plots, and how the legend names it.
    pub fn style(self) -> (Style, &'static str) {
        match self {
            Variant::Plain => (Style::LawPlain, "plain (wide, light solid)"),
            Variant::Clip => (Style::LawClip, "clip (dashed)"),
            Variant::Safe => (Style::LawSafe, "safe (dotted)"),
        }
    }
}
