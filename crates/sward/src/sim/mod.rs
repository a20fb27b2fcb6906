//! Simulation: the wind (§5). Collision, springs and recovery follow.

pub mod wind;
