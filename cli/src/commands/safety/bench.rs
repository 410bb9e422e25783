//! Running a law in chunks: the bench that runs one case three ways and
//! records every command.

use super::records::*;
use super::setup::*;
use crate::args::{Law, SimSettings};
use crate::runs;
use gic::control::{ControlError, Controller, Desired, SafeController, SafeStep};
use gic::nalgebra::SVector;
use gic::robot::SerialArm;
use gic::sim::{
    simulate_arm_on, simulate_arm_with_environment, ArmController, Clipped, Environment, Plant,
    RangeStop, Recording, Sample, SimConfig, SimError, StatefulCommand, Trajectory,
};

// ===================================================================== //
// Running a law in chunks.
// ===================================================================== //

/// `inner` seen from `t0`: `desired(t) = inner.desired(t0 + t)`.
pub(super) struct Shifted<'a> {
    pub(super) inner: &'a dyn Trajectory,
    pub(super) t0: f64,
}

impl Trajectory for Shifted<'_> {
    fn desired(&self, t: f64) -> Desired {
        self.inner.desired(self.t0 + t)
    }
}

/// A law resumed from a given internal state (the safe law's tank content at the
/// end of the previous chunk), so that chunking does not refill its tank.
pub(super) struct Resumed<'a, const N: usize> {
    pub(super) law: &'a dyn ArmController<N>,
    pub(super) state: Option<f64>,
}

impl<const N: usize> ArmController<N> for Resumed<'_, N> {
    fn command(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        previous: Option<&SVector<f64, N>>,
    ) -> Result<SVector<f64, N>, ControlError> {
        self.law.command(arm, q, qd, desired, previous)
    }

    fn lyapunov(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.law.lyapunov(arm, q, qd, desired)
    }

    fn dissipation_rate(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.law.dissipation_rate(arm, q, qd, desired)
    }

    /// The carried state, for a law that has one.
    fn initial_state(&self) -> Option<f64> {
        self.law.initial_state().map(|x| self.state.unwrap_or(x))
    }

    fn command_with_state(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        previous: Option<&SVector<f64, N>>,
        x: f64,
    ) -> Result<StatefulCommand<N>, ControlError> {
        self.law
            .command_with_state(arm, q, qd, desired, previous, x)
    }

    fn lyapunov_with_state(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        x: f64,
    ) -> Result<f64, ControlError> {
        self.law.lyapunov_with_state(arm, q, qd, desired, x)
    }

    fn dissipation_with_state(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        x: f64,
    ) -> Result<f64, ControlError> {
        self.law.dissipation_with_state(arm, q, qd, desired, x)
    }
}

/// The samples of a run (one per command), its range stops, and why it
/// stopped early if it did.
pub(super) struct Trace<const N: usize> {
    pub(super) samples: Vec<Sample<N>>,
    pub(super) range_stops: Vec<RangeStop>,
    pub(super) stop: Option<Stop>,
}

/// Where a run stands between chunks: the state and the law's internal state.
#[derive(Clone, Copy)]
pub(super) struct At<const N: usize> {
    pub(super) q: SVector<f64, N>,
    pub(super) qd: SVector<f64, N>,
    pub(super) x: Option<f64>,
}

/// Everything a run needs besides its law and case.
pub(super) struct Bench<'a, const N: usize> {
    pub(super) setup: &'a Setup<N>,
    pub(super) plant: Plant<'a, N>,
    pub(super) settings: SimSettings,
    /// Per case and law: the gains phases `(from [s], law)` (one from 0
    /// but for the stiffness step).
    pub(super) phases: Vec<[Vec<(f64, Controller)>; 3]>,
    /// Per case and law: the safe layer (built on the first phase's law).
    pub(super) case_safe: Vec<[SafeController<N>; 3]>,
}

pub(super) fn index(law: Law) -> usize {
    Law::ALL.iter().position(|l| *l == law).unwrap_or(0)
}

impl<const N: usize> Bench<'_, N> {
    /// Whether the safe runs go through [`SafeController::step`]
    /// ([`Self::simulate_stateful`]): with a torque-rate limit, which acts
    /// on the command sent that only `step` carries.
    pub(super) fn stateful(&self) -> bool {
        self.setup.limits.torque_rate().is_some()
    }

    /// Runs from the setup's `q0` at rest for `duration` seconds in chunks
    /// of [`CHUNK`], each under the law of the last of `phases` (`(from [s],
    /// law)`, the first from 0, each start a multiple of [`CHUNK`]) that has
    /// begun, with the tool against `env` if any; a chunk that fails is run
    /// again one hold at a time, so the samples up to the failing command
    /// are kept.
    pub(super) fn simulate_phases(
        &self,
        phases: &[(f64, &dyn ArmController<N>)],
        trajectory: &dyn Trajectory,
        duration: f64,
        env: Option<&dyn Environment>,
    ) -> Trace<N> {
        let period = self.setup.period;
        let chunk_cfg = runs::config(&self.settings, Some(period), CHUNK, period);
        let hold_cfg = runs::config(&self.settings, Some(period), period, period);
        let per_chunk = (CHUNK / period).round() as usize;
        let n_chunks = (duration / CHUNK).round().max(1.0) as usize;
        let mut trace = Trace {
            samples: Vec::with_capacity(n_chunks * per_chunk + 1),
            range_stops: Vec::new(),
            stop: None,
        };
        let mut at = At {
            q: self.setup.q0,
            qd: SVector::zeros(),
            x: None,
        };
        for k in 0..n_chunks {
            let t0 = k as f64 * CHUNK;
            let law = phases
                .iter()
                .rev()
                .find(|(from, _)| *from <= t0 + 1e-9)
                .map_or(phases[0].1, |(_, l)| *l);
            let go = |t: f64, cfg: &SimConfig, at: &mut At<N>, trace: &mut Trace<N>| {
                self.advance(law, trajectory, t, cfg, env, at, trace)
            };
            if let Err(e) = go(t0, &chunk_cfg, &mut at, &mut trace) {
                // Replay the chunk hold by hold from its start: same states,
                // same commands, up to the one that failed.
                let mut replay = at;
                for j in 0..per_chunk {
                    let tj = t0 + j as f64 * period;
                    if let Err(e) = go(tj, &hold_cfg, &mut replay, &mut trace) {
                        trace.stop = Some(stop(tj, &e));
                        return trace;
                    }
                }
                // The replay got through (a marginal failure that the
                // restarted step-size hint avoided): report the original.
                trace.stop = Some(stop(t0, &e));
                return trace;
            }
        }
        trace
    }

    /// One simulator call from `at` at absolute time `t0`; appends its
    /// samples (all but the first after the first call, which repeats the
    /// previous call's last) and range stops, and moves `at` to the end.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn advance(
        &self,
        law: &dyn ArmController<N>,
        trajectory: &dyn Trajectory,
        t0: f64,
        cfg: &SimConfig,
        env: Option<&dyn Environment>,
        at: &mut At<N>,
        trace: &mut Trace<N>,
    ) -> Result<(), SimError> {
        let shifted = Shifted {
            inner: trajectory,
            t0,
        };
        let resumed = Resumed { law, state: at.x };
        let rec = self.hold(&resumed, &shifted, at, cfg, env)?;
        let offset = trace.samples.last().map_or(0.0, |s| s.dissipated);
        let skip = usize::from(!trace.samples.is_empty());
        for mut s in rec.samples.into_iter().skip(skip) {
            s.t += t0;
            s.dissipated += offset;
            trace.samples.push(s);
        }
        for mut r in rec.range_stops {
            r.t += t0;
            trace.range_stops.push(r);
        }
        if let Some(last) = trace.samples.last() {
            *at = At {
                q: last.q,
                qd: last.qd,
                x: last.internal_state,
            };
        }
        Ok(())
    }

    /// The simulator from `at` under `law` for `cfg`, with the tool against
    /// `env` if any.
    pub(super) fn hold(
        &self,
        law: &dyn ArmController<N>,
        trajectory: &dyn Trajectory,
        at: &At<N>,
        cfg: &SimConfig,
        env: Option<&dyn Environment>,
    ) -> Result<Recording<N>, SimError> {
        let (plant, model) = (&self.plant, &self.setup.model);
        match env {
            Some(env) => simulate_arm_with_environment(
                plant, env, model, law, trajectory, &at.q, &at.qd, cfg,
            ),
            None => simulate_arm_on(plant, model, law, trajectory, &at.q, &at.qd, cfg),
        }
    }

    /// One run, reduced to its report row and plot data.
    pub(super) fn execute(&self, job: Job) -> Outcome {
        let case = &self.setup.cases[job.case];
        let i = index(job.controller);
        let traj: &dyn Trajectory = case.trajectory.as_ref();
        let phases = &self.phases[job.case][i];
        let clipped: Vec<(f64, Clipped<N>)> = phases
            .iter()
            .map(|(t, c)| (*t, Clipped::new(*c, &self.setup.limits)))
            .collect();
        let safe = &self.case_safe[job.case][i];
        let runners: Vec<(f64, &dyn ArmController<N>)> = match job.variant {
            Variant::Plain => phases
                .iter()
                .map(|(t, c)| (*t, c as &dyn ArmController<N>))
                .collect(),
            Variant::Clip => clipped
                .iter()
                .map(|(t, c)| (*t, c as &dyn ArmController<N>))
                .collect(),
            Variant::Safe => vec![(0.0, safe as &dyn ArmController<N>)],
        };
        let runtime = case.runtime.as_ref();
        let env = runtime
            .and_then(|r| r.wall.as_ref())
            .map(|w| w as &dyn Environment);
        let stateful = job.variant == Variant::Safe && (self.stateful() || runtime.is_some());
        let mut closure = None;
        let (trace, mut steps) = if stateful {
            let h = self.setup.period;
            let gains = |t: f64| {
                phases
                    .iter()
                    .skip(1)
                    .find(|(from, _)| (t - from).abs() < 0.5 * h)
                    .map(|(_, c)| *c)
            };
            let run =
                self.simulate_stateful(*safe, traj, case.duration, &gains, env, runtime.is_some());
            closure = run.closure;
            (run.trace, run.steps)
        } else {
            (
                self.simulate_phases(&runners, traj, case.duration, env),
                Vec::new(),
            )
        };
        let mut inconsistent = 0;
        if job.variant == Variant::Safe && !stateful {
            steps.reserve(trace.samples.len());
            for s in &trace.samples {
                let d = traj.desired(s.t);
                match safe.evaluate(&self.setup.model, &s.q, &s.qd, &d, None, s.internal_state) {
                    Ok(step) => {
                        if step.tau != s.tau {
                            inconsistent += 1;
                        }
                        steps.push(step);
                    }
                    Err(_) => inconsistent += 1,
                }
            }
        }
        let mut row = summarize(self, &job, &trace, &steps, inconsistent);
        if let Some(r) = runtime {
            row.change = Some(figures(r, &trace, &steps, closure, self.setup.period));
        }
        let every = (SETTLE_SAMPLE / self.setup.period).round().max(1.0) as usize;
        let coarse = trace
            .samples
            .iter()
            .enumerate()
            .step_by(every)
            .map(|(i, s)| Coarse {
                t: s.t,
                rotation_error: s.rotation_error_angle,
                position_error: s.position_error.norm(),
                tank: steps
                    .get(i)
                    .map(|st| (st.tank, st.tank_weight, st.feedforward_weight)),
            })
            .collect();
        let (torque, speed) = (self.setup.limits.torque(), self.setup.limits.joint_speed());
        let stride = (DENSE_PLOT_PERIOD / self.setup.period).round().max(1.0) as usize;
        let joints = if job.controller == PLOTTED {
            trace
                .samples
                .iter()
                .step_by(stride)
                .map(|s| Dense {
                    t: s.t,
                    tau: (0..N).map(|i| s.tau[i] / torque[i]).collect(),
                    qd: (0..N).map(|i| s.qd[i] / speed[i]).collect(),
                })
                .collect()
        } else {
            Vec::new()
        };
        Outcome {
            job,
            row,
            coarse,
            joints,
        }
    }
}

/// One run to do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Job {
    /// Index into the setup's cases.
    pub(super) case: usize,
    pub(super) controller: Law,
    pub(super) variant: Variant,
}

/// A sample every [`SETTLE_SAMPLE`] for the plots.
pub(super) struct Coarse {
    pub(super) t: f64,
    pub(super) rotation_error: f64,
    pub(super) position_error: f64,
    /// Safe runs: tank level [J], tank weight, feed-forward weight.
    pub(super) tank: Option<(f64, f64, f64)>,
}

/// A command of a [`PLOTTED`] run every [`DENSE_PLOT_PERIOD`]: `τᵢ/limitᵢ`
/// and `q̇ᵢ/limitᵢ`.
pub(super) struct Dense {
    pub(super) t: f64,
    pub(super) tau: Vec<f64>,
    pub(super) qd: Vec<f64>,
}

/// A run reduced: its row and what the plots need.
pub(super) struct Outcome {
    pub(super) job: Job,
    pub(super) row: Row,
    pub(super) coarse: Vec<Coarse>,
    pub(super) joints: Vec<Dense>,
}

pub(super) fn summarize<const N: usize>(
    b: &Bench<'_, N>,
    job: &Job,
    trace: &Trace<N>,
    steps: &[SafeStep<N>],
    inconsistent: usize,
) -> Row {
    let limits = &b.setup.limits;
    let s = &trace.samples;
    let done = trace.stop.is_none();
    let last = s.last().filter(|_| done);
    let safe = job.variant == Variant::Safe;
    let min = |f: fn(&SafeStep<N>) -> f64| {
        safe.then(|| steps.iter().map(f).fold(f64::INFINITY, f64::min))
    };
    let count = |f: fn(&SafeStep<N>) -> bool| safe.then(|| steps.iter().filter(|st| f(st)).count());
    // A command or speed that crossed the simulator's bound counts too.
    let with_crossing = |p: Option<Peak>, kind: &str, limit: &SVector<f64, N>| {
        let Some(stop) = trace.stop.as_ref().filter(|st| st.kind == kind) else {
            return p;
        };
        let Some((joint, value)) = stop.crossing else {
            return p;
        };
        let r = value.abs() / limit[joint];
        match p {
            Some(p) if p.ratio >= r => Some(p),
            _ => Some(Peak {
                ratio: r,
                joint,
                t: stop.t,
            }),
        }
    };
    let every = (SETTLE_SAMPLE / b.setup.period).round().max(1.0) as usize;
    Row {
        case: b.setup.cases[job.case].id.clone(),
        controller: job.controller,
        variant: job.variant,
        stop: trace.stop.clone(),
        samples: s.len(),
        torque: with_crossing(
            peak(s, limits.torque(), |s| s.tau),
            "diverged_torque",
            limits.torque(),
        ),
        applied: peak(s, limits.torque(), |s| s.applied),
        speed: with_crossing(
            peak(s, limits.joint_speed(), |s| s.qd),
            "diverged_joint_speed",
            limits.joint_speed(),
        ),
        range_stops: contacts(&trace.range_stops, b.setup.period),
        range_stop_holds: trace.range_stops.len(),
        first_range_stop: trace.range_stops.first().map(|r| (r.joint, r.t)),
        final_position_error: last.map_or(f64::NAN, |l| l.position_error.norm()),
        final_rotation_error: last.map_or(f64::NAN, |l| l.rotation_error_angle),
        settle_time: if done { settle_time(s, every) } else { None },
        min_tank: min(|st| st.tank),
        governed_steps: count(|st| st.governed),
        min_tank_weight: min(|st| st.tank_weight),
        min_feedforward_weight: min(|st| st.feedforward_weight),
        min_damping_scale: min(|st| st.damping_scale),
        clamped_steps: count(|st| st.clamped),
        command_step: command_step(&b.setup.model, s, limits.torque_rate(), b.setup.period),
        change: None,
        inconsistent,
    }
}

/// The largest change of the command sent, `u = τ − G(q)` of the model
/// (what the robot is sent and libfranka checks), between two consecutive
/// commands, from `u = 0` before the first (a robot holding itself): its
/// size (N·m, the largest joint) and, with a torque-rate limit `r`, the
/// largest `|Δuᵢ|/(rᵢ·period)`. `None` without samples.
pub(super) fn command_step<const N: usize>(
    model: &SerialArm<N>,
    samples: &[Sample<N>],
    rate: Option<&SVector<f64, N>>,
    period: f64,
) -> Option<CommandStep> {
    let mut last = SVector::<f64, N>::zeros();
    let mut out: Option<CommandStep> = None;
    for s in samples {
        let u = s.tau - model.gravity(&s.q);
        let d = u - last;
        last = u;
        let size = d.amax();
        let ratio = rate.map(|r| {
            (0..N)
                .map(|i| d[i].abs() / (r[i] * period))
                .fold(0.0, f64::max)
        });
        let o = out.get_or_insert(CommandStep {
            size: 0.0,
            ratio: rate.map(|_| 0.0),
        });
        o.size = o.size.max(size);
        if let (Some(a), Some(b)) = (o.ratio.as_mut(), ratio) {
            *a = a.max(b);
        }
    }
    out
}

/// The figures of a run of the case `r` (`steps` empty for plain and clip
/// runs; `closure` from the stateful run).
pub(super) fn figures<const N: usize>(
    r: &Runtime,
    trace: &Trace<N>,
    steps: &[SafeStep<N>],
    closure: Option<f64>,
    period: f64,
) -> ChangeFigures {
    let safe = !steps.is_empty();
    let pending = steps.iter().rposition(|s| s.change_pending);
    ChangeFigures {
        last_request: r.last_request,
        paid: safe.then(|| steps.iter().map(|s| s.change_energy.max(0.0)).sum()),
        applied_after: safe
            .then(|| pending.map_or(0.0, |k| ((k + 1) as f64 * period - r.last_request).max(0.0))),
        closure,
        final_force: r
            .wall
            .and(trace.stop.is_none().then_some(()))
            .and_then(|_| trace.samples.last())
            .map(|s| s.external.fixed_rows::<3>(0).norm()),
    }
}
