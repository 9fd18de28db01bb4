//! Reading and writing instances: TSPLIB ATSP files and points CSV.

pub mod points_csv;
pub mod tsplib;
