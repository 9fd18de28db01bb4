//! The paper's experiments (see reproduce).
