//! Experiments built from the search methods: equal-time comparisons and the paper's study.

pub mod compare;
pub mod reproduce;
