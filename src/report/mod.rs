//! Reports: figures drawn by the program itself (plotters, SVG) and markdown tables.

pub mod plot;
