//! A safe run through the stateful API: [`SafeController::step`] once per
//! period, as a robot's control loop calls it, each hold integrated by the
//! simulator (Dormand–Prince 5(4), as every other run). Used with
//! `--torque-rate` (the rate limit acts on the command sent, `τ − G`, which
//! only `step` carries from one period to the next) and for the run-time
//! cases (the applied target and gains, paid from the tank, are `step`'s
//! state).

use super::bench::{At, Bench, Shifted, Trace};
use super::records::stop;
use crate::runs;
use gic::control::{ControlError, Controller, Desired, SafeController, SafeStep};
use gic::nalgebra::SVector;
use gic::robot::SerialArm;
use gic::sim::{ArmController, Environment, SimError, Trajectory};

/// A torque computed outside the simulator and held for one period: what
/// the robot is sent between two [`SafeController::step`] calls. Its
/// Lyapunov function is the layer's passive `V_sat` (recorded, not used by
/// `gic safety`); it dissipates nothing of its own (`Sample::dissipated`
/// stays 0).
struct Held<'a, const N: usize> {
    layer: &'a SafeController<N>,
    tau: SVector<f64, N>,
}

impl<const N: usize> ArmController<N> for Held<'_, N> {
    fn command(
        &self,
        _: &SerialArm<N>,
        _: &SVector<f64, N>,
        _: &SVector<f64, N>,
        _: &Desired,
        _: Option<&SVector<f64, N>>,
    ) -> Result<SVector<f64, N>, ControlError> {
        Ok(self.tau)
    }

    fn lyapunov(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.layer.lyapunov(arm, q, qd, desired)
    }

    fn dissipation_rate(
        &self,
        _: &SerialArm<N>,
        _: &SVector<f64, N>,
        _: &SVector<f64, N>,
        _: &Desired,
    ) -> Result<f64, ControlError> {
        Ok(0.0)
    }
}

/// A stateful run: its trace, the step of every sample, and for a
/// run-time case the storage identity across the changes.
pub(super) struct StatefulRun<const N: usize> {
    pub(super) trace: Trace<N>,
    pub(super) steps: Vec<SafeStep<N>>,
    /// `max |(V + F)_before − (V + F + change_spill)_after|` over the steps
    /// with a change, over the largest `|V + F|` of the run (`None`: not
    /// asked, or no change).
    pub(super) closure: Option<f64>,
}

impl<const N: usize> Bench<'_, N> {
    /// Runs `layer` from the setup's `q0` at rest for `duration` s: at every
    /// period `gains(t)` (a run-time change of the law, if any) is set with
    /// [`SafeController::set_controller`], [`SafeController::step`] computes
    /// the torque for `trajectory.desired(t)`, and the plant holds it for one
    /// period (against `env` if any). Returns the trace (one sample per
    /// command, as the chunked runs), the step of every sample and, with
    /// `closure` (targets at rest), the storage identity across every
    /// change: the layer before the step evaluated at the previous applied
    /// target with its tank, `(V + F)_before`, against `V + F +
    /// change_spill` after it (`proofs-notes/safety.md` §16).
    pub(super) fn simulate_stateful(
        &self,
        mut layer: SafeController<N>,
        trajectory: &dyn Trajectory,
        duration: f64,
        gains: &dyn Fn(f64) -> Option<Controller>,
        env: Option<&dyn Environment>,
        closure: bool,
    ) -> StatefulRun<N> {
        let period = self.setup.period;
        let model = &self.setup.model;
        let hold_cfg = runs::config(&self.settings, Some(period), period, period);
        let n = (duration / period).round() as usize;
        let mut trace = Trace {
            samples: Vec::with_capacity(n + 1),
            range_stops: Vec::new(),
            stop: None,
        };
        let mut steps: Vec<SafeStep<N>> = Vec::with_capacity(n + 1);
        let mut at = At {
            q: self.setup.q0,
            qd: SVector::zeros(),
            x: None,
        };
        let (mut defect, mut scale, mut changed) = (0.0f64, 0.0f64, false);
        for k in 0..=n {
            let t = k as f64 * period;
            if let Some(c) = gains(t) {
                if let Err(error) = layer.set_controller(c) {
                    trace.stop = Some(stop(t, &SimError::Control { t: 0.0, error }));
                    break;
                }
            }
            let desired = trajectory.desired(t);
            let before = layer;
            let step = match layer.step(model, &at.q, &at.qd, &desired) {
                Ok(s) => s,
                Err(error) => {
                    trace.stop = Some(stop(t, &SimError::Control { t: 0.0, error }));
                    break;
                }
            };
            scale = scale.max((step.storage + step.tank_content).abs());
            let change = step.change_energy != 0.0 || step.change_spill != 0.0;
            if let (true, true, Some(prev)) = (closure, change, steps.last()) {
                let held = Desired::at_rest(prev.target);
                if let Ok(b) =
                    before.evaluate(model, &at.q, &at.qd, &held, None, before.tank_content())
                {
                    let lhs = b.storage + b.tank_content;
                    let rhs = step.storage + step.tank_content + step.change_spill;
                    scale = scale.max(lhs.abs());
                    defect = defect.max((rhs - lhs).abs());
                    changed = true;
                }
            }
            let held = Held {
                layer: &layer,
                tau: step.tau,
            };
            let now = Shifted {
                inner: trajectory,
                t0: t,
            };
            let rec = match self.hold(&held, &now, &at, &hold_cfg, env) {
                Ok(r) => r,
                Err(e) => {
                    trace.stop = Some(stop(t, &e));
                    break;
                }
            };
            let Some(mut first) = rec.samples.first().copied() else {
                break;
            };
            first.t = t;
            trace.samples.push(first);
            steps.push(step);
            // The last command is recorded, not held (as the chunked runs).
            if k == n {
                break;
            }
            for mut r in rec.range_stops {
                r.t += t;
                trace.range_stops.push(r);
            }
            if let Some(last) = rec.samples.last() {
                (at.q, at.qd) = (last.q, last.qd);
            }
        }
        StatefulRun {
            trace,
            steps,
            closure: (closure && changed).then(|| defect / scale.max(f64::MIN_POSITIVE)),
        }
    }
}
