//! Every integration test of the library but `control_alloc` (its own
//! binary: it installs a counting global allocator), as modules of one test
//! binary: one link and one set of monomorphised instances instead of one
//! per file. Each file keeps its own path, so proptest finds its regression
//! file beside it; run one file's tests with `cargo test --release --test all
//! <file stem>::`.

// Helpers shared by several files (`use crate::…` there).
#[macro_use]
mod common;
mod contact_common;
mod control_common;
mod guarantees_common;
mod robot_common;
mod safety_common;

#[path = "control_bits.rs"]
mod control_bits;
#[path = "control_gains.rs"]
mod control_gains;
#[path = "control_law.rs"]
mod control_law;
#[path = "control_nullspace.rs"]
mod control_nullspace;
#[path = "control_paper.rs"]
mod control_paper;
#[path = "control_potential.rs"]
mod control_potential;
#[path = "control_safety.rs"]
mod control_safety;
#[path = "control_stiffness.rs"]
mod control_stiffness;
#[path = "guarantees_bounded.rs"]
mod guarantees_bounded;
#[path = "guarantees_determinism.rs"]
mod guarantees_determinism;
#[path = "guarantees_messages.rs"]
mod guarantees_messages;
#[path = "guarantees_singular.rs"]
mod guarantees_singular;
#[path = "guarantees_tool.rs"]
mod guarantees_tool;
#[path = "guarantees_total.rs"]
mod guarantees_total;
#[path = "lie_accuracy.rs"]
mod lie_accuracy;
#[path = "lie_constructors.rs"]
mod lie_constructors;
#[path = "lie_props.rs"]
mod lie_props;
#[path = "lie_series.rs"]
mod lie_series;
#[path = "package_docs.rs"]
mod package_docs;
#[path = "package_layers.rs"]
mod package_layers;
#[path = "package_metadata.rs"]
mod package_metadata;
#[path = "robot_dh_bits.rs"]
mod robot_dh_bits;
#[path = "robot_dynamics.rs"]
mod robot_dynamics;
#[path = "robot_energy.rs"]
mod robot_energy;
#[path = "robot_generic.rs"]
mod robot_generic;
#[path = "robot_golden.rs"]
mod robot_golden;
#[path = "robot_kinematics.rs"]
mod robot_kinematics;
#[path = "robot_model.rs"]
mod robot_model;
#[path = "robot_payload.rs"]
mod robot_payload;
#[path = "robot_tool.rs"]
mod robot_tool;
#[path = "robot_urdf.rs"]
mod robot_urdf;
#[path = "sim_any_arm.rs"]
mod sim_any_arm;
#[path = "sim_arm.rs"]
mod sim_arm;
#[path = "sim_clipped.rs"]
mod sim_clipped;
#[path = "sim_contact.rs"]
mod sim_contact;
#[path = "sim_integrate.rs"]
mod sim_integrate;
#[path = "sim_interaction.rs"]
mod sim_interaction;
#[path = "sim_lyapunov.rs"]
mod sim_lyapunov;
#[path = "sim_paper.rs"]
mod sim_paper;
#[path = "sim_plant.rs"]
mod sim_plant;
#[path = "sim_plant_physics.rs"]
mod sim_plant_physics;
#[path = "sim_posture.rs"]
mod sim_posture;
#[path = "sim_rigid_body.rs"]
mod sim_rigid_body;
#[path = "sim_safety.rs"]
mod sim_safety;
#[path = "sim_safety_change.rs"]
mod sim_safety_change;
#[path = "sim_safety_effective.rs"]
mod sim_safety_effective;
#[path = "sim_safety_faults.rs"]
mod sim_safety_faults;
#[path = "sim_safety_gravity.rs"]
mod sim_safety_gravity;
#[path = "sim_safety_panda.rs"]
mod sim_safety_panda;
#[path = "sim_safety_rate.rs"]
mod sim_safety_rate;
#[path = "sim_settle.rs"]
mod sim_settle;
#[path = "sim_stiffness.rs"]
mod sim_stiffness;
#[path = "sim_trajectory.rs"]
mod sim_trajectory;
