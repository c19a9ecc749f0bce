//! Vibrating plates (`[plates]`, MD only): validated, and written back as the resolved input.
//! With plates the walls have no set temperature: `geometry.t_ratio` is absent, and the
//! temperatures that the drive gives are measured.

use super::{above_zero, bad, restitution, within, Engine, FlowCase, ParameterError};
use crate::config::{PlateConfig, PlatesConfig};

/// One plate's drive: its surface moves into the box by A(1 + sin(2πft + phase)), so that its
/// stroke 2A lies inside the slab.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateDrive {
    /// Amplitude A in mean free paths λ̄.
    pub amplitude: f64,
    /// Frequency f in cycles per mean free time τ̄ = λ̄/√(8T−/(πm)).
    pub frequency: f64,
    /// Restitution e against the plate.
    pub restitution: f64,
    /// Phase at t = 0, radians.
    pub phase: f64,
}

impl PlateDrive {
    /// The stroke 2A in λ̄: how far into the slab the plate reaches.
    pub fn stroke(&self) -> f64 {
        2.0 * self.amplitude
    }
}

/// The bottom and top plates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plates {
    pub bottom: PlateDrive,
    pub top: PlateDrive,
}

impl Plates {
    /// `[plates]` of an input with wall separation h: MD only, in the cases without shear
    /// ("none" and "I"), each amplitude at most h/8 (the two strokes take at most half the
    /// slab), frequencies in (0, 1e3] per mean free time.
    pub fn new(p: &PlatesConfig, h: f64, engine: Engine, case: FlowCase) -> Result<Self, ParameterError> {
        if engine != Engine::Md {
            return Err(bad(
                "plates",
                "[plates]",
                "absent with engine = \"dsmc\" (vibrating plates are simulated by MD)",
            ));
        }
        if case == FlowCase::II {
            return Err(bad(
                "plates",
                "[plates]",
                "absent with case = \"II\" (the plates do not shear the gas)",
            ));
        }
        Ok(Plates {
            bottom: drive("plates.bottom", &p.bottom, h)?,
            top: drive("plates.top", &p.top, h)?,
        })
    }

    pub fn resolved(&self) -> PlatesConfig {
        let echo = |d: &PlateDrive| PlateConfig {
            amplitude: d.amplitude,
            frequency: d.frequency,
            restitution: Some(d.restitution),
            phase: Some(d.phase),
        };
        PlatesConfig {
            bottom: echo(&self.bottom),
            top: echo(&self.top),
        }
    }
}

fn drive(table: &str, p: &PlateConfig, h: f64) -> Result<PlateDrive, ParameterError> {
    let key = |k: &str| format!("{table}.{k}");
    Ok(PlateDrive {
        amplitude: above_zero(&key("amplitude"), p.amplitude, h / 8.0)?,
        frequency: above_zero(&key("frequency"), p.frequency, 1e3)?,
        restitution: restitution(&key("restitution"), p.restitution.unwrap_or(1.0))?,
        phase: within(&key("phase"), p.phase.unwrap_or(0.0), 0.0, std::f64::consts::TAU)?,
    })
}
