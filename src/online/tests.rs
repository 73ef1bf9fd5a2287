//! Tests of the online stage against independent truth: synthetic measurements generated
//! by the closed form on a known soil (the identification must return that soil), true
//! motions with known slip (the fusion must return that slip), brute-force optima, and
//! sensor faults drawn by proptest.

mod adaptive;
mod faults;
mod identification;
mod sensors;
mod slip;
mod state;
