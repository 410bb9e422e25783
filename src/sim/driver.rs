//! The interval schedule shared by all plants: recording samples, control
//! periods, and one integrator call per interval.

use super::integrate::{dopri5, rk4, Dopri5Options, OdeState};
use super::{ControlTiming, Integrator, SimConfig, SimError};

/// `n_samples + 1` recorded instants `t = i·interval` for
/// `i = 0, per_sample, 2·per_sample, …`; the state advances one control
/// interval at a time.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Schedule {
    pub n_samples: usize,
    pub per_sample: usize,
    pub interval: f64,
}

fn ratio_as_count(num: f64, den: f64, what: &'static str) -> Result<usize, SimError> {
    let r = num / den;
    let n = r.round();
    if !r.is_finite() || n < 1.0 || (r - n).abs() > 1e-9 * n || n > 1e9 {
        return Err(SimError::InvalidConfig(what));
    }
    Ok(n as usize)
}

impl Schedule {
    pub fn new(config: &SimConfig) -> Result<Self, SimError> {
        let finite_pos = |x: f64| x.is_finite() && x > 0.0;
        if !finite_pos(config.duration) || !finite_pos(config.sample_period) {
            return Err(SimError::InvalidConfig(
                "duration and sample_period must be finite and > 0",
            ));
        }
        match config.integrator {
            Integrator::Rk4 { dt } if !finite_pos(dt) => {
                return Err(SimError::InvalidConfig("RK4 dt must be finite and > 0"))
            }
            Integrator::DormandPrince { rtol, atol } if !(finite_pos(rtol) && finite_pos(atol)) => {
                return Err(SimError::InvalidConfig(
                    "Dormand–Prince rtol and atol must be finite and > 0",
                ))
            }
            _ => {}
        }
        let n_samples = ratio_as_count(
            config.duration,
            config.sample_period,
            "duration must be an integer multiple of sample_period",
        )?;
        let (per_sample, interval) = match config.timing {
            ControlTiming::Continuous => (1, config.sample_period),
            ControlTiming::ZeroOrderHold { period } => {
                if !finite_pos(period) {
                    return Err(SimError::InvalidConfig(
                        "zero-order-hold period must be finite and > 0",
                    ));
                }
                let m = ratio_as_count(
                    config.sample_period,
                    period,
                    "sample_period must be an integer multiple of the zero-order-hold period",
                )?;
                (m, period)
            }
        };
        Ok(Self {
            n_samples,
            per_sample,
            interval,
        })
    }

    /// Time of interval boundary `i`.
    pub fn time(&self, i: usize) -> f64 {
        i as f64 * self.interval
    }
}

/// Advances a state over one interval with the configured integrator,
/// carrying the adaptive step size from one interval to the next.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Stepper {
    integrator: Integrator,
    hint: Option<f64>,
}

impl Stepper {
    pub fn new(integrator: Integrator) -> Self {
        Self {
            integrator,
            hint: None,
        }
    }

    pub fn advance<Y: OdeState, F>(
        &mut self,
        f: &mut F,
        t0: f64,
        t1: f64,
        y: &Y,
    ) -> Result<Y, SimError>
    where
        F: FnMut(f64, &Y) -> Result<Y, SimError>,
    {
        match self.integrator {
            Integrator::Rk4 { dt } => {
                // Slack so that an interval equal to dt is one step, not two.
                let steps = ((t1 - t0) / dt * (1.0 - 1e-12)).ceil().max(1.0) as usize;
                rk4(f, t0, t1, y, steps)
            }
            Integrator::DormandPrince { rtol, atol } => {
                let (y, stats) = dopri5(f, t0, t1, y, &Dopri5Options::new(rtol, atol), self.hint)?;
                self.hint = Some(stats.next_h);
                Ok(y)
            }
        }
    }
}
