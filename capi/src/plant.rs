//! `GicPlant`: a simulated robot (`gic::sim::Plant`, the library's own
//! plant: RK4 over the arm's rigid-body dynamics under a held torque) for
//! testing a C or C++ loop without hardware.

use gic::nalgebra::SVector;
use gic::sim::{GravityCompensation, Plant, PlantState};

use crate::arm::{ArmN, GicArm};
use crate::dof::dispatch;
use crate::limits::{GicLimits, LimitsN};
use crate::ptr::{self, finite_vector, same_dof, vector};
use crate::status::{guard, GicError, GicStatus, GIC_MAX_JOINTS};

/// A simulated robot: its own copy of an arm model (the true dynamics),
/// its state, whether it compensates gravity itself (adds `G(q)` of its
/// model, payload included, to what it is sent) and its actuator limits.
/// Opaque; `gic_plant_new`, `gic_plant_free`.
pub struct GicPlant {
    arm: ArmN,
    t: f64,
    q: [f64; GIC_MAX_JOINTS],
    qd: [f64; GIC_MAX_JOINTS],
    gravity_compensated: bool,
    torque_limits: Option<[f64; GIC_MAX_JOINTS]>,
}

/// A plant of the arm `arm` at rest at `q0` (`n` angles, rad), time 0,
/// applying what it is sent (no gravity compensation, no limits). Allocates.
#[no_mangle]
pub unsafe extern "C" fn gic_plant_new(
    arm: *const GicArm,
    q0: *const f64,
    n: usize,
    out: *mut *mut GicPlant,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `arm` NULL or live, `out` NULL or writable.
        let (arm, out) = unsafe { (ptr::handle(arm, "arm")?, ptr::out_ptr(out, "out")?) };
        same_dof("q0", n, arm.inner.dof())?;
        // SAFETY: `q0` valid for `n` reads.
        let q0 = unsafe { ptr::input(q0, n, "q0") }?;
        let mut q = [0.0; GIC_MAX_JOINTS];
        dispatch!(&arm.inner, ArmN, _a, N => {
            q[..N].copy_from_slice(finite_vector::<N>(q0, "q0")?.as_slice());
        });
        ptr::give(
            out,
            GicPlant {
                arm: arm.inner.clone(),
                t: 0.0,
                q,
                qd: [0.0; GIC_MAX_JOINTS],
                gravity_compensated: false,
                torque_limits: None,
            },
        );
        Ok(())
    })
}

/// Frees a plant (NULL: nothing).
#[no_mangle]
pub unsafe extern "C" fn gic_plant_free(plant: *mut GicPlant) {
    // SAFETY: `plant` is NULL or a live GicPlant not used afterwards.
    unsafe { ptr::free(plant) }
}

/// `on` non-zero: the plant adds its own `G(q)` to what it is sent (a UR
/// or Franka torque interface: send `GicSafeStep::command`); zero: it
/// applies what it is sent (send `GicSafeStep::tau`).
#[no_mangle]
pub unsafe extern "C" fn gic_plant_set_gravity_compensation(
    plant: *mut GicPlant,
    on: i32,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `plant` NULL or live, used by this thread only.
        let plant = unsafe { ptr::handle_mut(plant, "plant") }?;
        plant.gravity_compensated = on != 0;
        Ok(())
    })
}

/// Clamps the plant's actuator torque (after its gravity compensation) to
/// the torque limits of `limits` (of the plant's joint count).
#[no_mangle]
pub unsafe extern "C" fn gic_plant_set_torque_limits(
    plant: *mut GicPlant,
    limits: *const GicLimits,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `plant` NULL or live and unaliased, `limits` NULL or live.
        let (plant, limits) = unsafe {
            (
                ptr::handle_mut(plant, "plant")?,
                ptr::handle(limits, "limits")?,
            )
        };
        same_dof("limits", limits.inner.dof(), plant.arm.dof())?;
        let mut t = [0.0; GIC_MAX_JOINTS];
        dispatch!(&limits.inner, LimitsN, l, N => t[..N].copy_from_slice(l.torque().as_slice()));
        plant.torque_limits = Some(t);
        Ok(())
    })
}

/// Holds `sent` (`n` entries, N·m) for `dt` seconds (RK4 sub-steps of at
/// most 0.25 ms). Errors: `GIC_ERROR_SIMULATION` (diverged: a speed above
/// 50 rad/s or a command above 1e5 N·m, or a bad `dt`),
/// `GIC_ERROR_NON_FINITE`; the state is unchanged on an error.
/// Real-time safe (no allocation), though a simulation is no real-time task.
#[no_mangle]
pub unsafe extern "C" fn gic_plant_step(
    plant: *mut GicPlant,
    sent: *const f64,
    n: usize,
    dt: f64,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `plant` NULL or live, used by this thread only.
        let plant = unsafe { ptr::handle_mut(plant, "plant") }?;
        same_dof("sent", n, plant.arm.dof())?;
        // SAFETY: `sent` valid for `n` reads.
        let sent = unsafe { ptr::input(sent, n, "sent") }?;
        dispatch!(&plant.arm, ArmN, a, N => {
            let p = Plant {
                gravity_compensation: if plant.gravity_compensated {
                    GravityCompensation::Declared
                } else {
                    GravityCompensation::Off
                },
                torque_limits: plant.torque_limits.map(|t| vector::<N>(&t[..N])),
                ..Plant::new(a)
            };
            let mut state = PlantState {
                t: plant.t,
                q: SVector::<f64, N>::from_column_slice(&plant.q[..N]),
                qd: SVector::<f64, N>::from_column_slice(&plant.qd[..N]),
            };
            p.step(&mut state, &vector::<N>(sent), dt)?;
            plant.t = state.t;
            plant.q[..N].copy_from_slice(state.q.as_slice());
            plant.qd[..N].copy_from_slice(state.qd.as_slice());
        });
        Ok(())
    })
}

/// The plant's state: `q` and `qd` (`n` entries each; rad, rad/s) and `*t`
/// (s); any of the three may be NULL. Real-time safe.
#[no_mangle]
pub unsafe extern "C" fn gic_plant_state(
    plant: *const GicPlant,
    q: *mut f64,
    qd: *mut f64,
    n: usize,
    t: *mut f64,
    err: *mut GicError,
) -> GicStatus {
    guard(err, || {
        // SAFETY: `plant` NULL or live.
        let plant = unsafe { ptr::handle(plant, "plant") }?;
        same_dof("q", n, plant.arm.dof())?;
        if !q.is_null() {
            // SAFETY: `q` valid for `n` writes.
            unsafe { ptr::output(q, n, "q") }?.copy_from_slice(&plant.q[..n]);
        }
        if !qd.is_null() {
            // SAFETY: `qd` valid for `n` writes.
            unsafe { ptr::output(qd, n, "qd") }?.copy_from_slice(&plant.qd[..n]);
        }
        if !t.is_null() {
            // SAFETY: `t` valid for one write.
            unsafe { ptr::output(t, 1, "t") }?[0] = plant.t;
        }
        Ok(())
    })
}
