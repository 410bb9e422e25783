//! A safe run through the stateful API: [`SafeController::step`] once per
//! period, as a robot's control loop calls it, each hold integrated by the
//! simulator (Dormand–Prince 5(4), as every other run). Used with
//! `--torque-rate` (the rate limit acts on the command sent, `τ − G`, which
//! only `step` carries from one period to the next) and for the run-time
//! cases (the applied target and gains, paid from the tank, are `step`'s
//! state).

use super::bench::{Bench, Trace};
use super::records::stop;
use super::setup::CHUNK;
use crate::runs;
use gic::control::{ControlError, Controller, Desired, SafeController, SafeStep};
use gic::nalgebra::SVector;
use gic::robot::SerialArm;
use gic::sim::{simulate_arm_on, ArmController, SimError, Trajectory};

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

impl<const N: usize> Bench<'_, N> {
    /// Runs `layer` from the setup's `q0` at rest for `duration` s: at every
    /// period `gains(t)` (a run-time change of the law, if any) is set with
    /// [`SafeController::set_controller`], [`SafeController::step`] computes
    /// the torque for `trajectory.desired(t)`, and the plant holds it for one
    /// period. Returns the trace (one sample per command, as the chunked
    /// runs) and the step of every sample.
    pub(super) fn simulate_stateful(
        &self,
        mut layer: SafeController<N>,
        trajectory: &dyn Trajectory,
        duration: f64,
        gains: &dyn Fn(f64) -> Option<Controller>,
    ) -> (Trace<N>, Vec<SafeStep<N>>) {
        let period = self.setup.period;
        let hold_cfg = runs::config(&self.settings, Some(period), period, period);
        let n = (duration / period).round() as usize;
        let mut trace = Trace {
            samples: Vec::with_capacity(n + 1),
            range_stops: Vec::new(),
            stop: None,
        };
        let mut steps = Vec::with_capacity(n + 1);
        let (mut q, mut qd) = (self.setup.q0, SVector::<f64, N>::zeros());
        // Chunks of the other runs end on CHUNK; so does this one (n is a
        // multiple of CHUNK / period for every case).
        debug_assert!((duration / CHUNK - (duration / CHUNK).round()).abs() < 1e-9);
        for k in 0..=n {
            let t = k as f64 * period;
            if let Some(c) = gains(t) {
                if let Err(error) = layer.set_controller(c) {
                    trace.stop = Some(stop(t, &SimError::Control { t: 0.0, error }));
                    break;
                }
            }
            let desired = trajectory.desired(t);
            let step = match layer.step(&self.setup.model, &q, &qd, &desired) {
                Ok(s) => s,
                Err(error) => {
                    trace.stop = Some(stop(t, &SimError::Control { t: 0.0, error }));
                    break;
                }
            };
            let held = Held {
                layer: &layer,
                tau: step.tau,
            };
            let now = super::bench::Shifted {
                inner: trajectory,
                t0: t,
            };
            let rec = match simulate_arm_on(
                &self.plant,
                &self.setup.model,
                &held,
                &now,
                &q,
                &qd,
                &hold_cfg,
            ) {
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
                (q, qd) = (last.q, last.qd);
            }
        }
        (trace, steps)
    }
}
